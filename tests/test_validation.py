"""The rows of docs/validation.md: every check function in validation/ runs
here too, and every row it returns must pass."""
import pytest

from validation import report  # noqa: F401  (imports every check module, filling the registry)
from validation.check import REGISTRY, Context


@pytest.fixture(scope="module")
def ctx():
    return Context()          # shared runs between the checks, no figures


@pytest.mark.parametrize("registered", [pytest.param(r, marks=pytest.mark.slow) if r.slow else r
                                        for r in REGISTRY], ids=[r.function.__name__ for r in REGISTRY])
def test_validation_check_passes(registered, ctx):
    rows = registered.function(ctx)
    assert rows
    failed = [f"{r.name}: measured {r.measured} (tolerance {r.tolerance})" for r in rows if not r.passed]
    assert not failed, "; ".join(failed)


def test_report_renders_every_row():
    from validation.check import Check
    rows = [Check("Statics", "a | b", "ref", "< 1", "0.5", True, note="n"),
            Check("Numerics", "c", "ref", "< 1", "2", False, figure="img/validation/x.png")]
    text = report.render(rows, 1.0)
    assert "**1 of 2 checks pass.**" in text
    assert "| a \\| b | ref | < 1 | 0.5; n | pass |" in text and "**FAIL**" in text
    assert "![c](img/validation/x.png)" in text
