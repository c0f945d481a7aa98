"""A model's equations as derive recorded them (generated/<model>/equations.json),
for reading: ``ds.Model("tractor").describe()`` and ``dualsteer describe MODEL``.

The bodies, joints and loops as tables; each force element's law in LaTeX (rendered
by derive from the SymPy expression the model uses) with its symbols, their
parameter keys and units; the smooth functions the laws call; the states with
their tolerances; the sparsity of the iteration matrix dF/dy + c dF/dy'; the
operation counts before and after common-subexpression elimination.  Markdown
(``to_markdown``, what ``dualsteer describe`` prints and docs/equations.md is),
HTML for Jupyter (``_repr_html_``, the LaTeX typeset by the notebook's MathJax),
and the sparsity as a picture (``sparsity_png``: matplotlib, imported only then).
Never SymPy: the file is plain JSON.
"""
from __future__ import annotations

import html
import io
import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from .errors import InputError

FORMAT = 1                      # the equations.json format this module reads
FILE = "equations.json"
MARKER = "<!-- dualsteer-generated"


class DescriptionError(InputError):
    """A model without a usable equations.json (one line)."""


def read_description(name: str, folder: Path, manifest: dict) -> Description:
    """The description of model ``name`` from its generated ``folder``."""
    path = folder / FILE
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise DescriptionError(f"model {name!r}: {path} is missing; run `dualsteer derive --model {name}`") from None
    except (OSError, ValueError) as exc:
        raise DescriptionError(f"model {name!r}: {path}: not readable JSON ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT or data.get("model") != name:
        raise DescriptionError(f"model {name!r}: {path}: not an equations file of format {FORMAT} for this model")
    if data.get("source_hash") != manifest.get("source_hash"):
        raise DescriptionError(f"model {name!r}: {path} was made from other sources than its manifest; "
                               f"run `dualsteer derive --model {name}`")
    return Description(name, manifest.get("description", ""), data)


def _cell(text) -> str:
    """A Markdown table cell: pipes and line breaks would end it."""
    return str(text).replace("|", r"\vert ").replace("\n", " ")


def _math(latex: str) -> str:
    return f"${_cell(latex)}$"


def _table(head: list[str], rows: list[list]) -> list[str]:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return lines


def _what(symbol: dict) -> str:
    kind = symbol["kind"]
    if kind == "parameter":
        return f"parameter `{symbol['name']}`"
    if kind == "state":
        return f"state `{symbol['name']}`"
    if kind == "rate":
        return f"rate of state `{symbol['name']}`"
    if kind == "input":
        return f"input `{symbol['name']}`"
    if kind == "definition":
        out = symbol.get("output")
        return f"definition `{symbol['name']}`" + (f" (output `{out}`)" if out else "")
    return kind


@dataclass(frozen=True)
class Description:
    """The equations of one model (see the module docstring); ``data``: equations.json."""

    model: str
    summary: str
    data: dict

    # -- the parts ------------------------------------------------------------------------
    @property
    def bodies(self) -> list[dict]:
        return self.data["bodies"]

    @property
    def joints(self) -> list[dict]:
        return self.data["joints"]

    @property
    def loops(self) -> list[dict]:
        return self.data["loops"]

    @property
    def laws(self) -> list[dict]:
        """Each force element's law: element, kind, quantity, unit, doc, latex, expression
        (SymPy's text of it in the names of ``symbols``), symbols (what each is)."""
        return self.data["laws"]

    @property
    def states(self) -> list[dict]:
        return self.data["states"]

    @property
    def operations(self) -> dict:
        return self.data["operations"]

    @cached_property
    def sparsity(self) -> np.ndarray:
        """The structural non-zeros of dF/dy + c dF/dy' (n x n booleans: row = residual
        row, column = state)."""
        s = self.data["sparsity"]
        pattern = np.zeros((s["rows"], s["columns"]), dtype=bool)
        for i, columns in enumerate(s["pattern"]):
            pattern[i, columns] = True
        return pattern

    # -- pictures -------------------------------------------------------------------------
    def sparsity_figure(self):
        """The sparsity as a matplotlib Figure (``spy``; the rows' kinds marked)."""
        from matplotlib.figure import Figure

        n = self.data["sparsity"]["rows"]
        fig = Figure(figsize=(6, 6), dpi=100)
        ax = fig.add_subplot()
        ax.spy(self.sparsity, markersize=max(1.0, 300 / n))
        rows = self.data["rows"]
        starts = [i for i in range(1, len(rows)) if rows[i] != rows[i - 1]]
        for i in starts:
            ax.axhline(i - 0.5, color="0.7", linewidth=0.5)
        ax.set_yticks([0, *starts], [rows[0], *(rows[i] for i in starts)], fontsize=7)
        ax.set_title(f"{self.model}: dF/dy + c dF/dy', {n} x {n}, "
                     f"{self.data['sparsity']['nonzeros']} non-zeros", fontsize=9)
        ax.set_xlabel("state")
        fig.tight_layout()
        return fig

    def sparsity_png(self) -> bytes:
        """The sparsity picture as PNG bytes."""
        buffer = io.BytesIO()
        self.sparsity_figure().savefig(buffer, format="png")
        return buffer.getvalue()

    # -- text -----------------------------------------------------------------------------
    def to_markdown(self) -> str:
        """The whole description as Markdown (LaTeX between dollars)."""
        d = self.data
        n_states = len(self.states)
        algebraic = sum(1 for s in self.states if s["algebraic"])
        ops = self.operations
        sp = d["sparsity"]
        out = [f"{MARKER} model={self.model} source-hash={d['source_hash']} sympy={d['sympy']}: written by "
               f"`dualsteer describe {self.model}` from generated/{self.model}/{FILE}; do not edit -->",
               f"# The equations of model `{self.model}`", "",
               f"{self.summary}.  Derived with SymPy {d['sympy']} (source hash `{d['source_hash']}`): "
               f"{len(self.bodies)} bodies, {len(self.joints)} joints, {len(self.loops)} closed loops, "
               f"{len(self.laws)} force-element laws, {n_states} states ({algebraic} algebraic).", "",
               "## Bodies", ""]
        out += _table(["body", "what", "mass", "joint to its parent"],
                      [[f"`{b['name']}`", b["doc"], f"`{b['mass']}` [kg]" if b["mass"] else "massless",
                        f"`{b['joint']}`" if b["joint"] else "-"] for b in self.bodies])
        out += ["", "## Joints", ""]
        out += _table(["joint", "type", "parent", "child", "coordinates", "dependent"],
                      [[f"`{j['name']}`", j["type"], f"`{j['parent']}`", f"`{j['child']}`",
                        ", ".join(f"`{c}`" for c in j["coordinates"]), "yes" if j["dependent"] else "no"]
                       for j in self.joints])
        out += ["", "## Loops (closed-loop constraints)", "",
                "Each loop is closed by position constraints g(q) = 0 (and their rates), which "
                "fix its dependent coordinates.", ""]
        out += _table(["loop", "constraints", "equations"],
                      [[f"`{lp['name']}`", ", ".join(f"`{c}`" for c in lp["constraints"]), lp["equations"]]
                       for lp in self.loops])
        out += ["", "## Force elements", "",
                "Each law as the model evaluates it (SI units; a symbol's meaning below each).", ""]
        for law in self.laws:
            out += [f"### {law['element']}: {law['kind']} (`{law['quantity']}` [{law['unit']}])", "",
                    f"{law['doc']}.", "", "$$", law["latex"], "$$", ""]
            out += _table(["symbol", "is", "unit", "meaning"],
                          [[_math(s["latex"]), _what(s), s.get("unit", "-"), s.get("doc", "")]
                           for s in law["symbols"]])
            out.append("")
        if d["functions"]:
            out += ["### Smooth functions", ""]
            for f in d["functions"]:
                out += [f"{f['doc']}:", "", "$$", f["latex"], "$$", ""]
        out += ["## States", ""]
        out += _table(["#", "state", "block", "unit", "atol", "algebraic", "what"],
                      [[i, f"`{s['name']}`", s["block"], s["unit"], f"{s['atol']:g}", "yes" if s["algebraic"] else "no",
                        s["doc"]] for i, s in enumerate(self.states)])
        kinds: dict[str, int] = {}
        for kind in d["rows"]:
            kinds[kind] = kinds.get(kind, 0) + 1
        out += ["", "## The iteration matrix", "",
                f"{sp['matrix']} (the matrix IDA factorises): {sp['rows']} x {sp['columns']}, "
                f"{sp['nonzeros']} structural non-zeros ({100 * sp['nonzeros'] / (sp['rows'] * sp['columns']):.1f} %); "
                "rows: " + ", ".join(f"{v} {k}" for k, v in kinds.items()) + ".  The picture: "
                f"`dualsteer describe {self.model} --sparsity FILE.png` or "
                f"`ds.Model(\"{self.model}\").describe().sparsity_png()`.", "",
                "## Operation counts", "",
                "Operations as trees (a shared subexpression counted at each use) before "
                "common-subexpression elimination, and what the generated residual evaluates after it.", ""]
        r = ops["residual"]
        out += _table(["", "before CSE", "after CSE", "ratio"],
                      [["residual", f"{r['before_cse']:,}", f"{r['after_cse']:,}",
                        f"{r['before_cse'] / max(r['after_cse'], 1):.0f} x"]])
        out += ["", f"The residual program has {r['assignments']:,} assignments; its Jacobian "
                f"{ops['jacobian_terms']:,} terms; the outputs {ops['outputs_after_cse']:,} operations after CSE.", ""]
        return "\n".join(out)

    def _repr_markdown_(self) -> str:
        return self.to_markdown().split("\n", 1)[1]

    def _repr_html_(self) -> str:
        """HTML for Jupyter: tables and the laws ($$ LaTeX $$, typeset by MathJax)."""
        return _markdown_to_html(self.to_markdown().split("\n", 1)[1])

    def __str__(self) -> str:
        return self.to_markdown()


def _inline(text: str) -> str:
    """Escaped text with `code` spans (LaTeX between dollars is left for MathJax)."""
    parts = html.escape(text).split("`")
    return "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(parts))


def _markdown_to_html(markdown: str) -> str:
    """The subset of Markdown to_markdown writes (headings, paragraphs, tables, $$ blocks)."""
    out, table, math = [], [], None
    for line in markdown.split("\n") + [""]:
        if math is not None:
            if line == "$$":
                out.append("<div>$$" + html.escape(" ".join(math)) + "$$</div>")
                math = None
            else:
                math.append(line)
            continue
        if line.startswith("|"):
            table.append(line)
            continue
        if table:
            cells = [[c.strip() for c in row.strip("|").split(" | ")] for row in table if not row.startswith("|---")]
            head, body = cells[0], cells[1:]
            out.append("<table><thead><tr>" + "".join(f"<th>{_inline(c)}</th>" for c in head) + "</tr></thead><tbody>"
                       + "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in row) + "</tr>" for row in body)
                       + "</tbody></table>")
            table = []
        if line == "$$":
            math = []
        elif line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            out.append(f"<h{level}>{_inline(line[level:].strip())}</h{level}>")
        elif line:
            out.append(f"<p>{_inline(line)}</p>")
    return "\n".join(out)
