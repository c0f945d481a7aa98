"""Unit strings of the manifest (``"N m"``, ``"m^3/(s Pa)"``, ``"kg m^2"``) as
exponents of the SI base units, for the ``UnitDefinitions`` of an FMU."""
from __future__ import annotations

import re

BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
DERIVED = {
    "kg": {"kg": 1}, "m": {"m": 1}, "s": {"s": 1}, "A": {"A": 1}, "K": {"K": 1}, "mol": {"mol": 1},
    "cd": {"cd": 1}, "rad": {"rad": 1},
    "N": {"kg": 1, "m": 1, "s": -2}, "Pa": {"kg": 1, "m": -1, "s": -2},
    "J": {"kg": 1, "m": 2, "s": -2}, "W": {"kg": 1, "m": 2, "s": -3},
}
_FACTOR = re.compile(r"^([A-Za-z]+)(?:\^(-?\d+))?$")


class UnknownUnit(ValueError):
    pass


def _product(text: str, sign: int, into: dict) -> None:
    for token in text.split():
        if token == "1":
            continue
        match = _FACTOR.match(token)
        if not match or match.group(1) not in DERIVED:
            raise UnknownUnit(token)
        power = sign * int(match.group(2) or 1)
        for base, e in DERIVED[match.group(1)].items():
            into[base] = into.get(base, 0) + e * power


def base_units(unit: str) -> dict[str, int]:
    """``"N s/m"`` -> ``{"kg": 1, "s": -1}`` (zero exponents dropped; ``"1"`` -> {});
    :class:`UnknownUnit` for a unit that is not a product of SI units."""
    text = unit.strip()
    if not text:
        raise UnknownUnit(unit)
    num, _, den = text.partition("/")
    if "/" in den:
        raise UnknownUnit(unit)
    den = den.strip()
    if den.startswith("(") and den.endswith(")"):
        den = den[1:-1]
    elif "(" in den or ")" in den or "(" in num:
        raise UnknownUnit(unit)
    exps: dict[str, int] = {}
    _product(num, 1, exps)
    _product(den, -1, exps)
    return {b: exps[b] for b in BASE if exps.get(b)}
