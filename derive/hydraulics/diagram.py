"""The diagram of a circuit, drawn from its data file as a Mermaid flowchart
(GitHub and most Markdown viewers render it; docs/hydraulics.md embeds the
diagrams of the shipped circuits, and a test checks they are current).

Round nodes are the circuit's volumes (pressure states ``p_<node>``, with the
cylinder chambers on them), boxes its elements grouped as the data groups
them, and each connection to the tank gets its own tank symbol.  Arrows point
the way oil flows when the element works (pump -> line, line -> relief ->
tank); dotted arrows are signals (load sensing, the controller).

    python -m dualsteer.derive.hydraulics.diagram tractor orbitrol
    python -m dualsteer.derive.hydraulics.diagram --write docs/hydraulics.md

Plain data only: no sympy, nothing derived.
"""
from __future__ import annotations

import argparse
import sys
import tomllib
from pathlib import Path

from .blocks import expand_blocks

CIRCUITS_DIR = Path(__file__).resolve().parent.parent / "circuits"
# the port an element takes oil in by (others give it out); dotted: signal ports
INLETS = {"in", "P"}
SIGNALS = {"LS"}
PUMPS = {"flow_source", "gear_pump"}
SHIPPED = (("tractor", "simple"), ("tractor", "orbitrol"), ("toy", "simple"))
BEGIN = "<!-- circuit diagram {family}/{name}: generated, do not edit -->"
END = "<!-- end of circuit diagram {family}/{name} -->"


def load(family: str, name: str) -> dict:
    with (CIRCUITS_DIR / family / f"{name}.toml").open("rb") as f:
        return tomllib.load(f)


def _id(name: str) -> str:
    return "n_" + name.replace(".", "_")


def mermaid(data: dict, where: str = "circuit") -> str:
    nodes, elements = expand_blocks(data, where)
    lines = ["flowchart LR"]
    for name, spec in nodes.items():
        chambers = ", ".join(c.replace(".", " ") for c in spec.get("chambers", []))
        label = f"{name}<br/><small>{chambers}</small>" if chambers else name
        lines.append(f'  {_id(name)}(("{label}"))')
    groups: dict[str, list[str]] = {}
    for name, spec in elements.items():
        groups.setdefault(spec.get("group", name), []).append(name)
    tanks = 0
    edges = []
    for group, names in groups.items():
        lines.append(f'  subgraph g_{group}["{group}"]')
        for name in names:
            lines.append(f'    e_{name}["{name}<br/><small>{elements[name]["type"]}</small>"]')
        lines.append("  end")
        for name in names:
            spec = elements[name]
            if spec["type"] in PUMPS:             # a pump draws from the tank
                tanks += 1
                lines.append(f'  t{tanks}[/"tank"\\]')
                edges.append(f"  t{tanks} --> e_{name}")
            for port, node in spec.get("ports", {}).items():
                if node == "tank":
                    tanks += 1
                    lines.append(f'  t{tanks}[/"tank"\\]')
                    target = f"t{tanks}"
                else:
                    target = _id(node)
                if port in SIGNALS:
                    edges.append(f"  e_{name} -.-|{port}| {target}")
                elif port in INLETS:
                    edges.append(f"  {target} -->|{port}| e_{name}")
                else:
                    edges.append(f"  e_{name} -->|{port}| {target}")
            if spec.get("signal", "input") not in ("input", None) and spec["type"] == "switch_valve":
                edges.append(f"  e_{spec['signal']} -.->|signal| e_{name}")
    return "\n".join(lines + edges) + "\n"


def block(family: str, name: str) -> str:
    """The diagram as it stands in docs/hydraulics.md, between its markers."""
    data = load(family, name)
    return (BEGIN.format(family=family, name=name) + "\n```mermaid\n" + mermaid(data, f"{family}/{name}")
            + "```\n" + END.format(family=family, name=name))


def update(text: str) -> str:
    """``text`` with every shipped circuit's diagram block replaced by the current one."""
    for family, name in SHIPPED:
        begin, end = BEGIN.format(family=family, name=name), END.format(family=family, name=name)
        i, j = text.find(begin), text.find(end)
        if i < 0 or j < 0:
            raise ValueError(f"no diagram block for {family}/{name} (markers {begin!r} ... {end!r})")
        text = text[:i] + block(family, name) + text[j + len(end):]
    return text


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m dualsteer.derive.hydraulics.diagram",
                                     description="Mermaid diagram of a circuit from its data file.")
    parser.add_argument("family", nargs="?", help="model family (tractor, toy)")
    parser.add_argument("circuit", nargs="?", help="circuit name (simple, orbitrol)")
    parser.add_argument("--write", metavar="MARKDOWN", help="update the diagram blocks of this file")
    args = parser.parse_args(argv)
    if args.write:
        path = Path(args.write)
        path.write_text(update(path.read_text()))
        return 0
    if not (args.family and args.circuit):
        parser.error("give FAMILY CIRCUIT, or --write MARKDOWN")
    if not (CIRCUITS_DIR / args.family / f"{args.circuit}.toml").exists():
        parser.error(f"no circuit {args.family}/{args.circuit} (in {CIRCUITS_DIR})")
    sys.stdout.write(mermaid(load(args.family, args.circuit), f"{args.family}/{args.circuit}"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
