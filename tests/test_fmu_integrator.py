"""The FMU's integrator in C (export/c/bdf.c) on problems with independent
answers: a harmonic oscillator with an algebraic state (closed form), the
Robertson DAE (reference values of Hairer and Wanner, and its conservation
law), stops exactly at the requested times, and its dense LU against the
matrix it factored."""
from __future__ import annotations

import math
import subprocess
from importlib import resources

import pytest
from dualsteer.export.build import compiler

DRIVER = r"""
#include "bdf.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* y0' = y1, y1' = -y0, 0 = z - y0^2 - y1 */
static int osc_res(void *c, double t, const double *y, const double *yp, double *r) {
    (void)c; (void)t;
    r[0] = yp[0] - y[1]; r[1] = yp[1] + y[0]; r[2] = y[2] - y[0] * y[0] - y[1];
    return 0;
}
static int osc_jac(void *c, double t, const double *y, const double *yp, double cj, double *J) {
    (void)c; (void)t; (void)yp;
    for (int i = 0; i < 9; i++) J[i] = 0.0;
    J[0] = cj; J[3] = -1.0; J[4] = cj; J[1] = 1.0; J[8] = 1.0; J[2] = -2.0 * y[0]; J[5] = -1.0;
    return 0;
}
/* Robertson: y0' = -0.04 y0 + 1e4 y1 y2, y1' = 0.04 y0 - 1e4 y1 y2 - 3e7 y1^2, 0 = y0 + y1 + y2 - 1 */
static int rob_res(void *c, double t, const double *y, const double *yp, double *r) {
    (void)c; (void)t;
    r[0] = yp[0] + 0.04 * y[0] - 1e4 * y[1] * y[2];
    r[1] = yp[1] - 0.04 * y[0] + 1e4 * y[1] * y[2] + 3e7 * y[1] * y[1];
    r[2] = y[0] + y[1] + y[2] - 1.0;
    return 0;
}
static int rob_jac(void *c, double t, const double *y, const double *yp, double cj, double *J) {
    (void)c; (void)t; (void)yp;
    J[0] = cj + 0.04; J[1] = -0.04; J[2] = 1.0;
    J[3] = -1e4 * y[2]; J[4] = cj + 1e4 * y[2] + 6e7 * y[1]; J[5] = 1.0;
    J[6] = -1e4 * y[1]; J[7] = 1e4 * y[1]; J[8] = 1.0;
    return 0;
}

int main(void) {
    double atol[3] = {1e-10, 1e-10, 1e-10};
    bdf_t *b = bdf_create(3, calloc, free);
    b->res = osc_res; b->jac = osc_jac; b->rtol = 1e-8; b->atol = atol; b->hmax = 0.5; b->max_steps = 100000;
    double y[3] = {1.0, 0.0, 1.0}, yp[3] = {0.0, -1.0, 0.0};
    bdf_start(b, 0.0, y, yp, 0.1);
    int exact = 1;
    for (int k = 1; k <= 100; k++) {
        if (bdf_advance(b, 0.1 * k, y, yp) != BDF_OK) return 1;
        exact = exact && b->tn == 0.1 * k;
    }
    printf("osc %.17g %.17g %.17g %.17g %d %ld\n", y[0], y[1], y[2], yp[0], exact, b->nst);
    double ratol[3] = {1e-12, 1e-14, 1e-10};
    b->res = rob_res; b->jac = rob_jac; b->rtol = 1e-8; b->atol = ratol; b->hmax = 1e3;
    double z[3] = {1.0, 0.0, 0.0}, zp[3] = {-0.04, 0.04, 0.0};
    bdf_start(b, 0.0, z, zp, 40.0);
    if (bdf_advance(b, 40.0, z, zp) != BDF_OK) return 2;
    printf("rob %.17g %.17g %.17g %ld\n", z[0], z[1], z[2], b->nst);
    /* LU of a matrix that needs row interchanges */
    int n = 9, piv[9];
    double A[81], LU[81], x[9], rhs[9];
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) A[j * n + i] = LU[j * n + i] = ((i * 7 + j * 3) % 5) - 2.0 + (i == (j + 4) % n) * 3.0;
    for (int i = 0; i < n; i++) rhs[i] = x[i] = 1.0 + i;
    if (dense_lu(LU, n, piv) != 0) return 3;
    dense_solve(LU, n, piv, x);
    double worst = 0.0;
    for (int i = 0; i < n; i++) {
        double s = -rhs[i];
        for (int j = 0; j < n; j++) s += A[j * n + i] * x[j];
        if (fabs(s) > worst) worst = fabs(s);
    }
    int swaps = 0;
    for (int k = 0; k < n; k++) swaps += piv[k] != k;
    printf("lu %.3g %d\n", worst, swaps);
    return 0;
}
"""


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    cc = compiler()
    if cc is None:
        pytest.skip("no C compiler")
    folder = tmp_path_factory.mktemp("bdf")
    c = resources.files("dualsteer.export").joinpath("c")
    (folder / "driver.c").write_text(DRIVER)
    for name in ("bdf.c", "bdf.h"):
        (folder / name).write_bytes(c.joinpath(name).read_bytes())
    subprocess.run([cc, "-O2", "-std=c99", "-Wall", "-Werror", "-I", str(folder), "-o", str(folder / "driver"),
                    str(folder / "driver.c"), str(folder / "bdf.c"), "-lm"], check=True)
    done = subprocess.run([str(folder / "driver")], capture_output=True, text=True, check=True)
    return {line.split()[0]: [float(v) for v in line.split()[1:]] for line in done.stdout.splitlines()}


def test_the_oscillator_follows_its_closed_form(results):
    y0, y1, z, y0p, exact, steps = results["osc"]
    assert y0 == pytest.approx(math.cos(10.0), abs=2e-6)
    assert y1 == pytest.approx(-math.sin(10.0), abs=2e-6)
    assert z == pytest.approx(y0 * y0 + y1, abs=1e-9)          # the algebraic equation holds
    assert y0p == pytest.approx(y1, abs=1e-6)
    assert exact == 1                                           # every stop reached exactly
    assert steps < 2000


def test_robertson_reaches_the_reference_values(results):
    """Hairer & Wanner, Solving ODEs II, the Robertson problem at t = 40."""
    y0, y1, y2, steps = results["rob"]
    assert y0 == pytest.approx(0.7158270687, rel=1e-5)
    assert y1 == pytest.approx(9.185534764e-6, rel=1e-4)
    assert y2 == pytest.approx(0.2841637457, rel=1e-5)
    assert y0 + y1 + y2 == pytest.approx(1.0, abs=1e-9)           # to the Newton tolerance (atol 1e-10)
    assert steps < 1000


def test_the_lu_solves_with_row_interchanges(results):
    worst, swaps = results["lu"]
    assert swaps > 0
    assert worst < 1e-12
