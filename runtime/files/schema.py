"""Declared schemas of the files a user writes, and the one check of a table
read from such a file against its schema (``dualsteer.runtime.files.schema``).

A schema is a tree of :class:`Table` classes (msgspec Structs: unknown keys are
refused, ``bool`` is no number, a string no number) whose fields declare their
type, bounds, unit, default and meaning::

    class Solver(Table):
        rtol: Annotated[float, number(gt=0, lt=1, doc="relative tolerance")] = 1e-5

:func:`validate` converts a table into such a tree, or raises the loader's
:class:`~dualsteer.runtime.errors.InputError` with one line ``<file>: key
'<key>': <what is allowed>, got <value>``: what is allowed is said from the
declaration of the field (``must be > 0 [s]``), the value is the one in the
file.  Checks that need several keys or the model (a channel or input exists)
are a Table's ``check(self, context)`` method: :func:`validate` runs it on every
table of the tree after the conversion (a table before the tables inside it;
a ``check`` that returns a dict gives that context to the tables inside it),
and a check raises :class:`Fault` with the key relative to its table.

:func:`schema_keys` lists the keys of a schema with their meaning, unit and default
(the reference tables of docs/files.md are made from it).

msgspec was chosen over pydantic (docs/errors.md, "How files are validated"):
it imports in a fifth of the time and defines a schema in microseconds, which
every command that reads a scenario pays.
"""
from __future__ import annotations

import re
import sys
import types
import typing
from typing import Annotated, Any, ClassVar, Literal, Union, get_args, get_origin

import msgspec

from ..errors import InputError, finite_number, quoted, shown

__all__ = ["Table", "Fault", "number", "integer", "text", "flag", "validate", "convert_table", "check_table",
           "schema_keys", "Finite", "plain_name", "field", "UNSET"]

_BIG = sys.float_info.max
UNSET = msgspec.UNSET
field = msgspec.field


class Fault(Exception):
    """A failed check of a table: ``key`` relative to the table (``""``: the
    table itself), ``what`` is allowed (and was found)."""

    def __init__(self, key: str | None, what: str):
        super().__init__(what)
        self.key, self.what = key, what


class Table(msgspec.Struct, forbid_unknown_fields=True, kw_only=True, frozen=True):
    """A table of a user's file.  ``unknown``: what an unknown key of it is;
    ``required``: what a missing key is; ``what``: what the table must be."""

    unknown: ClassVar[str] = "unknown"
    required: ClassVar[str] = "required"
    what: ClassVar[str] = "must be a table"

    def check(self, context):
        """Checks between keys and against ``context``; raise :class:`Fault`."""
        return None


def number(*, gt=None, ge=None, lt=None, le=None, unit: str = "", doc: str = "",
           allowed: str = "") -> msgspec.Meta:
    """A finite number (an int or a float, no bool, no NaN, no inf) within bounds."""
    lower = {"gt": gt} if gt is not None else {"ge": -_BIG if ge is None else ge}
    upper = {"lt": lt} if lt is not None else {"le": _BIG if le is None else le}
    return msgspec.Meta(**lower, **upper, description=doc or None,
                        extra={"unit": unit, "allowed": allowed, "kind": "number"})


Finite = Annotated[float, number()]


def integer(*, ge: int = 1, le: int | None = None, doc: str = "", allowed: str = "") -> msgspec.Meta:
    """An integer (no bool, no float) from ``ge`` (to ``le``)."""
    bounds = {"ge": ge} | ({"le": le} if le is not None else {})
    return msgspec.Meta(**bounds, description=doc or None, extra={"allowed": allowed, "kind": "integer"})


def text(allowed: str, doc: str = "") -> msgspec.Meta:
    """A string that is not blank and holds no NUL (``allowed``: what it names,
    e.g. ``"must be a file name (string)"``)."""
    return msgspec.Meta(pattern=r"^[^\x00]*[^\x00\s][^\x00]*$", description=doc or None,
                        extra={"allowed": allowed, "kind": "text"})


def flag(doc: str = "") -> msgspec.Meta:
    return msgspec.Meta(description=doc or None, extra={"allowed": "must be true or false"})


PLAIN_NAME = "a plain name of up to 100 printable characters without / or \\"


def plain_name(value: str) -> bool:
    """A name that may name a folder: not blank, up to 100 printable characters,
    no / or \\, not . or .."""
    return (bool(value.strip()) and len(value) <= 100 and value not in (".", "..")
            and not any(c in value for c in "/\\") and value.isprintable())


# -- loading -------------------------------------------------------------------------------------

def validate(table, schema, where: str, error: type[InputError], context=None,
         prefix: str = ""):
    """``table`` (from a file named ``where`` in messages) as a ``schema`` tree,
    checked (:meth:`Table.check` with ``context``); ``prefix``: the key of
    ``table`` within its file.  Any fault is one ``error`` line."""
    return check_table(convert_table(table, schema, where, error, prefix), where, error, context, prefix)


def convert_table(table, schema, where: str, error: type[InputError], prefix: str = ""):
    """``table`` converted to ``schema`` (types, bounds, unknown and missing
    keys), without the checks of :meth:`Table.check`."""
    table = _plain_floats(table)
    try:
        return msgspec.convert(table, schema, strict=True)
    except msgspec.ValidationError as exc:
        key, what = _explain(str(exc), table, schema)
        raise error(_line(where, _join(prefix, key), what)) from None
    except RecursionError:
        raise error(f"{where}: nested too deeply") from None


def check_table(tree, where: str, error: type[InputError], context=None, prefix: str = ""):
    """Run the :meth:`Table.check` of every table in ``tree``; returns ``tree``."""
    try:
        _check(tree, prefix, context)
    except _Located as exc:
        raise error(_line(where, exc.key, exc.what)) from None
    return tree


def _plain_floats(value):
    """``value`` with subclasses of float (numpy's float64, from the Python API)
    as floats, which msgspec takes as numbers only when exactly float."""
    if isinstance(value, float):
        return float(value) if type(value) is not float else value
    if isinstance(value, dict):
        return {k: _plain_floats(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain_floats(v) for v in value]
    if isinstance(value, tuple):
        return tuple(_plain_floats(v) for v in value)
    return value


class _Located(Exception):
    def __init__(self, key: str, what: str):
        self.key, self.what = key, what


def _check(node, key: str, context) -> None:
    if isinstance(node, Table):
        try:
            given = node.check(context)
        except Fault as fault:
            raise _Located(_join(key, fault.key), fault.what) from None
        inner = context if given is None else given
        for info in msgspec.structs.fields(node):
            _check(getattr(node, info.name), _join(key, info.encode_name), inner)
    elif isinstance(node, dict):
        for k, v in node.items():
            _check(v, _join(key, str(k)), context)
    elif isinstance(node, list):
        for k, v in enumerate(node):
            _check(v, f"{key}[{k}]", context)



def _is_union(annotation) -> bool:
    """``Union[X, Y]`` and ``X | Y`` alike (ruff's UP007 writes the second)."""
    return get_origin(annotation) in (Union, types.UnionType)

def _join(prefix: str, key: str | None) -> str:
    if not key:
        return prefix
    if key.startswith("["):
        return prefix + key
    return f"{prefix}.{key}" if prefix else key


def _line(where: str, key: str, what: str) -> str:
    return f"{where}: key {quoted(key)}: {what}" if key else f"{where}: {what}"


# -- saying what went wrong ------------------------------------------------------------------------

_AT = re.compile(r" - at `\$([^`]*)`$")
_SEGMENT = re.compile(r"\.([^.\[]+)|\[(\d+|\.\.\.)\]")


def _explain(message: str, table, schema) -> tuple[str, str]:
    """The key and the one-line reason of msgspec's ``message`` about ``table``."""
    at = _AT.search(message)
    body = message[:at.start()] if at else message
    path = [m.group(1) if m.group(1) is not None else m.group(2)
            for m in _SEGMENT.finditer(at.group(1))] if at else []
    if path and path[-1] == "kind":                 # the tag of a profile-like union
        key, value, annotation = _locate(path[:-1], table, schema)
        if _tags(annotation) and isinstance(value, dict):
            return _join(key, "kind"), f"allowed {', '.join(_tags(annotation))}, got {shown(value.get('kind'))}"
    if path and path[-1].isdigit() and _shape(_locate(path, table, schema)[2]) == "":
        # an item of a list of numbers or names: said of the list, with the item's place
        key, items, listed = _locate(path[:-1], table, schema)
        item = _locate(path, table, schema)
        if _meta(listed).get("allowed"):
            return key, f"{allowed(listed, items)}, got {shown(items)}"
        return key, f"{allowed(item[2], item[1])} (item {path[-1]}), got {shown(item[1])}"
    key, value, annotation = _locate(path, table, schema)
    struct = _struct_of(annotation, value)
    if body.startswith("Object contains unknown field") and struct is not None and isinstance(value, dict):
        names = _names(struct)
        tag = struct.__struct_config__.tag_field
        extra = sorted(str(k) for k in value if k not in names and k != tag) or [body]
        return _join(key, extra[0]), f"{struct.unknown} (allowed: {', '.join(sorted(names))})"
    if body.startswith("Object missing required field") and isinstance(value, dict):
        tags = _tags(annotation)
        missing = body[len("Object missing required field `"):-1]
        if tags and missing == "kind":
            return _join(key, "kind"), f"allowed {', '.join(tags)}, got None"
        if struct is not None:
            info = _fields(struct).get(missing)
            unit = _meta(info.type).get("unit") if info else ""
            doc = _doc(info.type) if info else ""
            return _join(key, missing), (struct.required + (f" [{unit}]" if unit else "")
                                         + (f" ({doc})" if doc and struct.required == "required" else ""))
    return key, f"{allowed(annotation, value)}, got {shown(value)}"


def _locate(path: list[str], table, schema):
    """The key, value and declared type at msgspec's ``path`` within ``table``
    (a ``[...]``, an entry of a table of user-chosen keys, is found again as
    the first entry that does not convert)."""
    key, value, annotation = "", table, schema
    for seg in path:
        annotation = _plain(annotation, value)
        origin = get_origin(annotation)
        if seg == "..." and isinstance(value, dict) and origin is dict:
            inner = get_args(annotation)[1]
            for k, v in value.items():
                try:
                    msgspec.convert(v, inner, strict=True)
                except msgspec.ValidationError:
                    key, value, annotation = _join(key, str(k)), v, inner
                    break
            else:
                return key, value, annotation
        elif seg.isdigit() and isinstance(value, list) and int(seg) < len(value):
            key, value = f"{key}[{seg}]", value[int(seg)]
            annotation = get_args(annotation)[0] if origin in (list, tuple) and get_args(annotation) else Any
        elif isinstance(value, dict):
            struct = _struct_of(annotation, value)
            if struct is None:
                return key, value, annotation
            info = next((i for i in _fields(struct).values() if i.encode_name == seg), None)
            key, value = _join(key, seg), value.get(seg)
            annotation = info.type if info is not None else Any
        else:
            return key, value, annotation
    return key, value, annotation


def _plain(annotation, value):
    """``annotation`` without Annotated; for a union, the member ``value`` is for."""
    while get_origin(annotation) is Annotated:
        annotation = get_args(annotation)[0]
    if _is_union(annotation):
        struct = _struct_of(annotation, value)
        if struct is not None:
            return struct
        given = [m for m in get_args(annotation) if m is not msgspec.UnsetType and m is not type(None)]
        if len(given) == 1:
            return _plain(given[0], value)
        like = [m for m in given if _shape(m) == _shape(type(value))]     # the member of the value's shape
        return _plain(like[0], value) if len(like) == 1 else annotation
    return annotation


def _shape(annotation) -> str:
    """``"list"``, ``"table"`` or ``""``: which values of a file a type takes."""
    while get_origin(annotation) is Annotated:
        annotation = get_args(annotation)[0]
    base = get_origin(annotation) or annotation
    if base in (list, tuple):
        return "list"
    if base is dict or (isinstance(base, type) and issubclass(base, msgspec.Struct)):
        return "table"
    return ""


def _members(annotation) -> list:
    while get_origin(annotation) is Annotated:
        annotation = get_args(annotation)[0]
    return list(get_args(annotation)) if _is_union(annotation) else [annotation]


def _tags(annotation) -> list[str]:
    return [m.__struct_config__.tag for m in _members(annotation)
            if isinstance(m, type) and issubclass(m, msgspec.Struct) and m.__struct_config__.tag]


def _struct_of(annotation, value):
    """The Table class ``value`` is declared as (for a tagged union: by its tag)."""
    members = _members(annotation)
    structs = [m for m in members if isinstance(m, type) and issubclass(m, msgspec.Struct)]
    if len(structs) == 1 and not structs[0].__struct_config__.tag and (len(members) == 1 or isinstance(value, dict)):
        return structs[0]
    if isinstance(value, dict):
        for s in structs:
            if s.__struct_config__.tag == value.get(s.__struct_config__.tag_field or "type"):
                return s
    return None


def _fields(struct) -> dict:
    return {i.encode_name: i for i in msgspec.structs.fields(struct)}


def _names(struct) -> set[str]:
    return set(_fields(struct))


def _meta(annotation) -> dict:
    """The ``extra`` of the msgspec.Meta of an Annotated type (its unit, what is allowed)."""
    out = {}
    if _is_union(annotation):            # X | UnsetType (an optional key): X's
        given = [m for m in get_args(annotation) if m is not msgspec.UnsetType and m is not type(None)]
        if len(given) == 1:
            annotation = given[0]
    if get_origin(annotation) is Annotated:
        for m in get_args(annotation)[1:]:
            if isinstance(m, msgspec.Meta):
                out.update(m.extra or {})
                for bound in ("gt", "ge", "lt", "le"):
                    if getattr(m, bound) is not None and abs(getattr(m, bound)) != _BIG:
                        out[bound] = getattr(m, bound)
    return out


def _doc(annotation) -> str:
    """The meaning of a declared key (its Meta's description)."""
    if _is_union(annotation):
        given = [m for m in get_args(annotation) if m is not msgspec.UnsetType and m is not type(None)]
        annotation = given[0] if len(given) == 1 else annotation
    if get_origin(annotation) is Annotated:
        return next((m.description for m in get_args(annotation)[1:]
                     if isinstance(m, msgspec.Meta) and m.description), "")
    return ""


_OPERATORS = {"gt": ">", "ge": ">=", "lt": "<", "le": "<="}


def allowed(annotation, value=None) -> str:
    """What a value of the declared type must be, e.g. ``must be > 0 [s]``
    (for a finite number given: the bound it breaks)."""
    meta = _meta(annotation)
    unit = f" [{meta['unit']}]" if meta.get("unit") else ""
    if meta.get("allowed"):
        said = meta["allowed"]
        return (said() if callable(said) else said) + unit
    kind = meta.get("kind")
    bounds = [(b, meta[b]) for b in ("gt", "ge", "lt", "le") if b in meta]
    if kind == "number":
        if not finite_number(value):
            return f"must be a finite number{unit}"
        broken = [f"{_OPERATORS[b]} {v:g}" for b, v in bounds
                  if not {"gt": value > v, "ge": value >= v, "lt": value < v, "le": value <= v}[b]]
        if not broken:                  # a finite number of a type msgspec does not take as one
            return f"must be a finite number{unit}"
        return f"must be {broken[0]}{unit}"
    if kind == "integer":
        if "ge" in meta and "le" in meta:
            return f"must be an integer from {meta['ge']} to {meta['le']}"
        return f"must be an integer >= {meta.get('ge', 1)}"
    base = _plain(annotation, value)
    if base is bool:
        return "must be true or false"
    if base is str:
        return "must be a string"
    if base in (int, float):
        return "must be a finite number" if base is float else "must be an integer"
    if get_origin(base) is Literal:
        return f"allowed {', '.join(str(a) for a in get_args(base))}"
    if isinstance(base, type) and issubclass(base, Table):
        return base.what
    if get_origin(base) is dict:
        return "must be a table"
    if get_origin(base) in (list, tuple):
        return "must be a list"
    return "not allowed"


# -- the schema as documentation -------------------------------------------------------------------

def schema_keys(schema, prefix: str = "", kind: str = "") -> list[tuple[str, str, str, str, str]]:
    """``(key, meaning, what is allowed, unit, default)`` of every key of
    ``schema``, the keys of the tables inside it as ``table.key`` (``<name>``:
    a key the user chooses, ``[]``: an item of a list; the keys of one kind of
    a tagged table say ``(kind = "...")``)."""
    rows = []
    hints = typing.get_type_hints(schema, include_extras=True)
    for info in msgspec.structs.fields(schema):
        annotation = hints.get(info.name, info.type)
        key = _join(prefix, info.encode_name)
        doc = _doc(annotation) or _table_doc(annotation)
        rows.append((key, f'(kind = "{kind}") {doc}' if kind else doc, _kind_of(annotation),
                     _meta(annotation).get("unit", ""), _default(info)))
        for name, table in _inner_tables(annotation):
            tag = table.__struct_config__.tag or ""
            rows += schema_keys(table, key + name, tag)
    return rows


def _table_doc(annotation) -> str:
    base = _plain(annotation, None)
    if isinstance(base, type) and issubclass(base, Table) and base.__doc__:
        return base.__doc__.split("\n\n")[0].replace("\n", " ").split(": ", 1)[-1].strip()
    return ""


def _kind_of(annotation) -> str:
    """What a key takes, for the reference tables: ``finite number > 0``, ``table``, ..."""
    meta = _meta(annotation)
    bounds = " and ".join(f"{_OPERATORS[b]} {meta[b]:g}" for b in ("gt", "ge", "lt", "le") if b in meta)
    if meta.get("kind") == "number":
        return f"finite number {bounds}".strip()
    if meta.get("kind") == "integer":
        return f"integer {bounds}".strip()
    members = [m for m in _members(annotation) if m is not msgspec.UnsetType]
    names = []
    for m in members:
        base = _plain(m, None)
        origin = get_origin(base)
        names.append("true or false" if base is bool else "string" if base is str
                     else "finite number" if base in (int, float) and base is not int else "integer" if base is int
                     else " or ".join(f'"{a}"' for a in get_args(base)) if origin is Literal
                     else "list" if origin in (list, tuple) else "table" if origin is dict
                     or isinstance(base, type) and issubclass(base, msgspec.Struct) else "")
    return " or ".join(dict.fromkeys(n for n in names if n))


def _default(info) -> str:
    """A key's default as written in TOML (``required``, or blank for none or a table)."""
    if info.default is msgspec.NODEFAULT and info.default_factory is msgspec.NODEFAULT:
        return "required"
    value = info.default
    if value is msgspec.NODEFAULT or value is UNSET or isinstance(value, (Table, dict, list)) and not value:
        return ""
    if isinstance(value, Table):
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, tuple):
        return repr(list(value))
    return repr(value)


def _inner_tables(annotation) -> list[tuple[str, type]]:
    base = annotation
    while get_origin(base) is Annotated:
        base = get_args(base)[0]
    if isinstance(base, type) and issubclass(base, Table):
        return [("", base)]
    if get_origin(base) is dict:
        return [(".<name>" + name, t) for name, t in _inner_tables(get_args(base)[1])]
    if get_origin(base) in (list, tuple) and get_args(base):
        return [("[]" + name, t) for name, t in _inner_tables(get_args(base)[0])]
    if _is_union(base):
        return [("", m) for m in get_args(base) if isinstance(m, type) and issubclass(m, Table)]
    return []
