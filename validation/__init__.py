"""Validation of the model against independent references: every check is a
function returning :class:`~validation.check.Check` rows; ``make validate``
runs them all into docs/validation.md (``python -m validation.report``) and
tests/test_validation.py runs the same functions and asserts they pass."""
