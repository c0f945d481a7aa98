"""Macros of circuit data: a block expands into nodes and elements (plain data,
no sympy, so that the diagram can be drawn without deriving anything)."""
from __future__ import annotations


def switch_valve_block(name: str, line_a: list[str], line_b: list[str], doc: str) -> dict:
    """The nodes and elements of one of the seed's simple steering blocks (a constant-flow pump,
    relief valve, closed-centre switch valve, two lines with their chambers and
    anti-cavitation check valves), with the parameter keys ``circuit.<name>.*``."""
    key = f"circuit.{name}"
    width = f"{key}.relief_width"
    nodes = {
        f"{name}_pump": {"doc": f"the line between pump and valve, {doc}", "volume": f"{key}.pump_volume"},
        f"{name}_A": {"doc": f"line A ({', '.join(line_a)}), {doc}", "volume": f"{key}.line_volume",
                      "chambers": list(line_a)},
        f"{name}_B": {"doc": f"line B ({', '.join(line_b)}), {doc}", "volume": f"{key}.line_volume",
                      "chambers": list(line_b)},
    }
    elements = {
        f"{name}_pump": {"type": "flow_source", "doc": f"pump of the {doc}", "group": name,
                         "ports": {"out": f"{name}_pump"}, "keys": {"flow": f"{key}.pump_flow"}},
        f"{name}_relief": {"type": "relief_valve", "doc": f"relief valve of the {doc}", "group": name,
                           "ports": {"in": f"{name}_pump", "out": "tank"},
                           "keys": {"setting": f"{key}.relief_pressure", "gain": f"{key}.relief_gain",
                                    "width": width}},
        name: {"type": "switch_valve", "doc": doc, "group": name, "centre": "closed",
               "ports": {"P": f"{name}_pump", "T": "tank", "A": f"{name}_A", "B": f"{name}_B"},
               "keys": {"area": f"{key}.valve_area", "discharge": f"{key}.valve_discharge",
                        "width": f"{key}.valve_width", "pipe_resistance": f"{key}.pipe_resistance"}},
    }
    for line in "AB":
        elements[f"{name}_makeup_{line}"] = {
            "type": "check_valve", "doc": f"anti-cavitation valve of line {line}, {doc}", "group": name,
            "ports": {"in": "tank", "out": f"{name}_{line}"},
            "keys": {"cracking": f"{key}.makeup_cracking", "gain": f"{key}.makeup_gain", "width": width}}
    return {"nodes": nodes, "elements": elements}


def expand_blocks(data: dict, where: str) -> tuple[dict, dict]:
    """The nodes and element specs of circuit ``data``, its blocks expanded (in
    file order: blocks first, then the file's own nodes and elements)."""
    nodes, elements = {}, {}
    for name, block in data.get("blocks", {}).items():
        if block.get("type") != "switch_valve_block" or set(block) != {"type", "line_a", "line_b", "doc"}:
            raise ValueError(f"{where}: blocks.{name}: a block is {{type = \"switch_valve_block\", "
                             "line_a = [...], line_b = [...], doc = \"...\"}")
        expanded = switch_valve_block(name, block["line_a"], block["line_b"], block["doc"])
        nodes.update(expanded["nodes"])
        elements.update(expanded["elements"])
    for section, into in (("nodes", nodes), ("elements", elements)):
        for name, spec in data.get(section, {}).items():
            if name in into:
                raise ValueError(f"{where}: {section}.{name} declared twice (also by a block)")
            into[name] = spec
    return nodes, elements
