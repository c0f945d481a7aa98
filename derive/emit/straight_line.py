# --- straight-line lowering (copied verbatim from derive/emit/straight_line.py) ---
# numba's front end types every scalar operation on its own (about 1 ms each),
# which made the first compile of the tractor take a minute.  The generated
# functions are straight-line scalar code, so each jitted function below calls
# one ``numba.extending.intrinsic`` whose code generator lowers the body of a
# plain-Python function of this module (``_residual`` ...) to LLVM IR directly:
# + - * / and comparisons as numba lowers them for float64 (error_model
# 'numpy'), everything else (math functions, **, abs) through numba's own
# implementations.  The plain-Python functions run unchanged in CPython.
# numba's cache is keyed on this file, so it follows any change to the bodies
# or to this lowering.
#
# A long body is lowered as several internal LLVM functions, called in order
# (LLVM's optimisation and code generation take time superlinear in the size
# of a function); a value that one part computes and a later part reads is
# passed on in a stack array.
#
# Grammar of a lowered body (anything else is an error at compile time):
#   name = expression          name = array[k]          array[k] = expression
#   array[i, j] = expression   a docstring
# expressions: float and int constants, names, + - * / ** (binary), unary - and
# +, comparisons (one operator), and / or, ``a if cond else b`` (both sides are
# evaluated: the code is pure), math.<f>(...), max, min, abs, and calls of
# module-level helpers whose body is ``return expression`` of their arguments.
import ast as _ast
import inspect as _inspect
import math as _math
import operator as _operator
import re as _re
import sys as _sys

from llvmlite import ir as _ir
from numba.core import cgutils as _cgutils
from numba.core import types as _types
from numba.core.callconv import NumpyErrorModel as _NumpyErrorModel
from numba.core.typing import signature as _signature
from numba.extending import intrinsic as _intrinsic  # noqa: F401 (the generated modules use it: they hold this text)

_DOUBLE = _ir.DoubleType()
_I32 = _ir.IntType(32)
_I64 = _ir.IntType(64)
_ARITHMETIC = {_ast.Add: "fadd", _ast.Sub: "fsub", _ast.Mult: "fmul", _ast.Div: "fdiv"}
_COMPARE = {_ast.Lt: "<", _ast.LtE: "<=", _ast.Gt: ">", _ast.GtE: ">=", _ast.Eq: "=="}
_PART_SIZE = 40000         # characters of source lowered into one LLVM function
_IDENTIFIER = _re.compile(r"[A-Za-z_][A-Za-z_0-9]*")
_SOURCE = {}


def _definitions():
    """The module's function definitions by name (parsed once, at the first compile)."""
    if not _SOURCE:
        text = _inspect.getsource(_sys.modules[__name__])
        _SOURCE.update({node.name: node for node in _ast.parse(text).body if isinstance(node, _ast.FunctionDef)})
        _SOURCE[" lines"] = text.splitlines()
    return _SOURCE


def _is_docstring(st):
    return isinstance(st, _ast.Expr) and isinstance(st.value, _ast.Constant) and isinstance(st.value.value, str)


class _Array:
    """An array argument: numba type, data pointer, shape and strides."""

    __slots__ = ("type", "data", "shape", "strides")

    def __init__(self, aryty, data, shape, strides):
        self.type, self.data, self.shape, self.strides = aryty, data, list(shape), list(strides)

    def values(self):
        return [self.data, *self.shape, *self.strides]


class _Deferred:
    """A value read from memory where it is first used in the current LLVM
    function: ``name = array[k]`` (``subscript``), or a value an earlier part
    computed (``slot`` of the slot array)."""

    __slots__ = ("subscript", "slot", "value")

    def __init__(self, subscript=None, slot=None):
        self.subscript, self.slot, self.value = subscript, slot, None


class _Lowering:
    """Lowers statements into one LLVM function through ``builder``."""

    def __init__(self, context, builder, function, env, slots=None):
        self.context, self.builder, self.function = context, builder, function
        self.env, self.slots = env, slots           # slots: slot-array pointer
        self.impls = {}

    def fail(self, node, what):
        raise NotImplementedError(f"{__name__}.{self.function}, line {getattr(node, 'lineno', '?')}: "
                                  f"{what}: {_ast.unparse(node)}")

    def call(self, fn, args):
        """numba's implementation of ``fn`` on float64 arguments."""
        key = (fn, len(args))
        if key not in self.impls:
            sig = _signature(_types.float64, *([_types.float64] * len(args)))
            self.impls[key] = self.context.get_function(fn, sig)
        return self.impls[key](self.builder, tuple(args))

    def slot(self, k):
        return self.builder.gep(self.slots, [_ir.Constant(_I32, 0), _ir.Constant(_I32, k)])

    def pointer(self, node, env):
        array = env.get(node.value.id) if isinstance(node.value, _ast.Name) else None
        if not isinstance(array, _Array):
            self.fail(node, "not an array argument")
        items = node.slice.elts if isinstance(node.slice, _ast.Tuple) else [node.slice]
        if len(items) != array.type.ndim or not all(
                isinstance(i, _ast.Constant) and type(i.value) is int for i in items):
            self.fail(node, f"index of a {array.type.ndim}-d array is not {array.type.ndim} integer constants")
        if array.type.layout == "C" and len(items) == 1:
            return self.builder.gep(array.data, [_ir.Constant(_I64, items[0].value)])
        return _cgutils.get_item_pointer2(self.context, self.builder, array.data, array.shape, array.strides,
                                          array.type.layout, [_ir.Constant(_I64, i.value) for i in items])

    def value(self, node, env):
        b = self.builder
        kind = type(node)
        if kind is _ast.Name:
            v = env.get(node.id)
            if v is None:
                self.fail(node, "unknown name")
            if type(v) is _Deferred:
                if v.value is None:
                    v.value = b.load(self.pointer(v.subscript, env) if v.slot is None else self.slot(v.slot))
                return v.value
            return v
        if kind is _ast.BinOp:
            left, right = self.value(node.left, env), self.value(node.right, env)
            op = _ARITHMETIC.get(type(node.op))
            if op is not None:
                return getattr(b, op)(left, right)
            if type(node.op) is _ast.Pow:
                return self.call(_operator.pow, [left, right])
        elif kind is _ast.Constant and type(node.value) in (int, float):
            return _ir.Constant(_DOUBLE, float(node.value))
        elif kind is _ast.UnaryOp:
            if type(node.op) is _ast.USub:          # as numba: -0.0 - x
                return b.fsub(_ir.Constant(_DOUBLE, -0.0), self.value(node.operand, env))
            if type(node.op) is _ast.UAdd:
                return self.value(node.operand, env)
        elif kind is _ast.Call and not node.keywords:
            return self.called(node, [self.value(a, env) for a in node.args])
        elif kind is _ast.Subscript:
            return b.load(self.pointer(node, env))
        elif kind is _ast.IfExp:
            return b.select(self.value(node.test, env), self.value(node.body, env), self.value(node.orelse, env))
        elif kind is _ast.Compare and len(node.ops) == 1:
            left, right = self.value(node.left, env), self.value(node.comparators[0], env)
            if type(node.ops[0]) is _ast.NotEq:
                return b.fcmp_unordered("!=", left, right)
            if type(node.ops[0]) in _COMPARE:
                return b.fcmp_ordered(_COMPARE[type(node.ops[0])], left, right)
        elif kind is _ast.BoolOp:
            out = self.value(node.values[0], env)
            for v in node.values[1:]:
                v = self.value(v, env)
                out = b.and_(out, v) if type(node.op) is _ast.And else b.or_(out, v)
            return out
        self.fail(node, "not supported by the straight-line lowering")

    def called(self, node, args):
        b, f = self.builder, node.func
        if (type(f) is _ast.Attribute and type(f.value) is _ast.Name and f.value.id == "math"
                and callable(getattr(_math, f.attr, None))):
            return self.call(getattr(_math, f.attr), args)
        if type(f) is not _ast.Name:
            self.fail(node, "unsupported call")
        if f.id in ("max", "min") and args:
            # as numba's max/min: keep the first unless a later one compares greater (less)
            out = args[0]
            for v in args[1:]:
                out = b.select(b.fcmp_ordered(">" if f.id == "max" else "<", v, out), v, out)
            return out
        if f.id == "abs" and len(args) == 1:
            return self.call(abs, args)
        helper = _definitions().get(f.id)
        if helper is None:
            self.fail(node, "unknown function")
        params = [a.arg for a in helper.args.args]
        body = [st for st in helper.body if not _is_docstring(st)]
        if len(params) != len(args) or len(body) != 1 or type(body[0]) is not _ast.Return:
            self.fail(node, "helper is not `return expression` of its arguments")
        return self.value(body[0].value, dict(zip(params, args)))

    def statements(self, statements, passed=()):
        """Lower ``statements``; the values named in ``passed`` (name -> slot)
        are also stored in the slot array for later parts."""
        b, env = self.builder, self.env
        for st in statements:
            if type(st) is not _ast.Assign or len(st.targets) != 1:
                self.fail(st, "not an assignment")
            target = st.targets[0]
            if type(target) is _ast.Name:
                if type(st.value) is _ast.Subscript:
                    env[target.id] = _Deferred(subscript=st.value)
                    continue
                env[target.id] = value = self.value(st.value, env)
                if target.id in passed:
                    b.store(value, self.slot(passed[target.id]))
            elif type(target) is _ast.Subscript:
                b.store(self.value(st.value, env), self.pointer(target, env))
            else:
                self.fail(st, "unsupported assignment target")


def _parts(statements, lines):
    """Consecutive parts of about _PART_SIZE characters of source each, and the
    names each part reads."""
    parts, reads, size = [[]], [set()], 0
    for st in statements:
        text = lines[st.lineno - 1][st.col_offset:] if st.end_lineno == st.lineno else _ast.unparse(st)
        if parts[-1] and size + len(text) > _PART_SIZE:
            parts.append([])
            reads.append(set())
            size = 0
        parts[-1].append(st)
        reads[-1].update(_IDENTIFIER.findall(text))
        size += len(text)
    return parts, reads


def _lowered(name):
    """Code generator of an intrinsic: the body of the module's function ``name``
    with the intrinsic's arguments bound to its parameters."""

    def codegen(context, builder, sig, args):
        fn = _definitions()[name]
        statements = [st for st in fn.body if not _is_docstring(st)]
        bound = []                          # (parameter, _Array or scalar value)
        for param, ty, value in zip(fn.args.args, sig.args, args):
            if isinstance(ty, _types.Array):
                ary = context.make_array(ty)(context, builder, value=value)
                value = _Array(ty, ary.data, _cgutils.unpack_tuple(builder, ary.shape, ty.ndim),
                               _cgutils.unpack_tuple(builder, ary.strides, ty.ndim))
            bound.append((param.arg, value))
        parts, reads = _parts(statements, _definitions()[" lines"])
        if len(parts) < 2 or not isinstance(context.error_model, _NumpyErrorModel):
            _Lowering(context, builder, name, dict(bound)).statements(statements)
            return context.get_dummy_value()

        # which part defines each name, which names later parts read (slots)
        loads, defined_in = {}, {}
        for k, part in enumerate(parts):
            for st in part:
                target = st.targets[0] if type(st) is _ast.Assign else None
                if type(target) is _ast.Name:
                    if type(st.value) is _ast.Subscript:
                        loads[target.id] = st.value
                    else:
                        defined_in[target.id] = k
        slots, live_in = {}, []
        for k, names in enumerate(reads):
            earlier = sorted(v for v in names if defined_in.get(v, k) < k)
            for v in earlier:
                slots.setdefault(v, len(slots))
            live_in.append(earlier)
        passed = [{} for _ in parts]
        for v, slot in slots.items():
            passed[defined_in[v]][v] = slot

        with builder.goto_entry_block():       # no zero fill: every slot is written before it is read
            slot_array = builder.alloca(_ir.ArrayType(_DOUBLE, max(len(slots), 1)), name="slots")
        flat = [v for _, value in bound for v in (value.values() if isinstance(value, _Array) else [value])]
        fnty = _ir.FunctionType(_ir.VoidType(), [v.type for v in flat] + [slot_array.type])
        for k, part in enumerate(parts):
            fname = f"{__name__}.{name}.part{k}"
            while fname in builder.module.globals:
                fname += "_"
            part_fn = _ir.Function(builder.module, fnty, name=fname)
            part_fn.linkage = "internal"
            part_fn.attributes.add("noinline")
            for arg in part_fn.args:        # arrays do not overlap (documented); slots are the parts' own
                if isinstance(arg.type, _ir.PointerType):
                    arg.add_attribute("noalias")
            it = iter(part_fn.args)
            env = {}
            for param, value in bound:
                if isinstance(value, _Array):
                    nd = value.type.ndim
                    env[param] = _Array(value.type, next(it), [next(it) for _ in range(nd)],
                                        [next(it) for _ in range(nd)])
                else:
                    env[param] = next(it)
            for v, subscript in loads.items():
                env[v] = _Deferred(subscript=subscript)
            for v in live_in[k]:
                env[v] = _Deferred(slot=slots[v])
            part_builder = _ir.IRBuilder(part_fn.append_basic_block("entry"))
            _Lowering(context, part_builder, name, env, next(it)).statements(part, passed[k])
            part_builder.ret_void()
            builder.call(part_fn, flat + [slot_array])
        return context.get_dummy_value()

    return codegen
# --- end of the straight-line lowering ---
