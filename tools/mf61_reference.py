"""Reference values of MF 6.1 from an independent implementation, for
tests/test_mf61.py: TyreDyn (github.com/NiekvanRossem/TyreDyn, Python, after
Pacejka 2012 and the MF-Tyre 6.2 equation manual), evaluated on
tests/data/mf61_example.tir and written to tests/data/mf61_reference.json
with the commit it came from.

    python tools/mf61_reference.py /path/to/TyreDyn [commit]

TyreDyn is not a dependency of dualsteer: run this by hand when the example
file changes (numpy is all TyreDyn needs with validate=False)."""
from __future__ import annotations

import itertools
import json
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
TIR = ROOT / "tests" / "data" / "mf61_example.tir"
OUT = ROOT / "tests" / "data" / "mf61_reference.json"
LOADS = (1500.0, 4000.0, 7000.0)                    # [N]
SLIP_ANGLES = (-0.2, -0.05, 0.0, 0.03, 0.15)        # [rad]
SLIPS = (-0.3, -0.04, 0.0, 0.02, 0.2)               # [1]
CAMBERS = (-0.05, 0.0, 0.04)                        # [rad]
SPEED = 1e7     # [m/s]: 4.E6's cos'(alpha) = Vcx / (|Vc| + 0.1) equals cos(alpha) to 1e-8


def main(checkout: str, commit: str = "") -> None:
    sys.path.insert(0, checkout)
    import src.initialize_tyre as init
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy(TIR, Path(tmp) / TIR.name)
        init.TYRE_DIR = Path(tmp)
        tyre = init.Tyre(TIR.name, validate=False, print_status=False, check_limits=False,
                         use_turn_slip=False, use_alpha_star=True, use_gamma_star=True, use_lmu_star=True)
    # TyreDyn 4b10d78's force module reads zeta_default, which the model stores as _zeta_default
    # (no turn slip: every zeta is 1); the equations are TyreDyn's as they are
    if not hasattr(type(tyre), "zeta_default"):
        tyre.zeta_default = tyre._zeta_default
    rows = []
    for fz, sa, sl, ia in itertools.product(LOADS, SLIP_ANGLES, SLIPS, CAMBERS):
        kw = {"IA": ia, "VX": SPEED, "N": SPEED / 0.3135, "P": 220000.0}
        rows.append({"FZ": fz, "SA": sa, "SL": sl, "IA": ia,
                     "FX0": float(np.squeeze(tyre.find_fx_pure(sl, fz, **kw))),
                     "FY0": float(np.squeeze(tyre.find_fy_pure(sa, fz, **kw))),
                     "MZ0": float(np.squeeze(tyre.find_mz_pure(sa, fz, **kw))),
                     "FX": float(np.squeeze(tyre.find_fx_combined(sa, sl, fz, **kw))),
                     "FY": float(np.squeeze(tyre.find_fy_combined(sa, sl, fz, **kw)))})
    OUT.write_text(json.dumps({"source": f"TyreDyn (github.com/NiekvanRossem/TyreDyn) {commit}".strip(),
                               "tir": str(TIR.relative_to(ROOT)), "speed_m_s": SPEED, "rows": rows},
                              indent=0) + "\n")
    print(f"{len(rows)} rows -> {OUT}")


if __name__ == "__main__":
    main(*sys.argv[1:])
