# dualsteer-generated model=toy source-hash=ba9cc2452c82febf4d35 sympy=1.14.0
# GENERATED FILE - do not edit. Made by derive/ from the model structure in
# derive/models.py (one articulation, one cylinder, one valve (fast tests)).
# Regenerate with `dualsteer derive` (or `make derive`); `dualsteer derive --check`
# fails when this file is stale.
"""numba backend of model 'toy' (generated).

``residual``, ``iteration_matrix`` and ``outputs`` fill caller-provided arrays (orders in
their docstrings; an output array must not overlap the inputs).  Each jitted function runs
the plain-Python function of the same name with a leading underscore, lowered to LLVM by
the straight-line lowering below.  Nothing is compiled at import: ``compile_functions()`` compiles
(or loads from numba's cache) what ``SIGNATURES`` lists."""
import math

import numba as nb
import numpy as np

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

_f = nb.float64
_in = nb.types.Array(nb.float64, 1, 'C', readonly=True)
_out = nb.types.Array(nb.float64, 1, 'C')
_out2 = nb.types.Array(nb.float64, 2, 'C')
N_STATES = 13
N_PARAMETERS = 59
N_INPUTS = 1
N_OUTPUTS = 33


def _Fade(x, w):
    return ((0.0) if (x <= 0.0) else ((x*x*x)*(10.0*(w*w) - 15.0*w*x + 6.0*(x*x))/(w**5.0)) if (w > x) else (1.0))


def _Fade_dx(x, w):
    return ((0.0) if (x <= 0.0) else (30.0*(x*x)*((-w + x)*(-w + x))/(w**5.0)) if (w > x) else (0.0))


def _Ramp(x, w):
    return ((0.0) if (x <= 0.0) else ((x*x*x)*(6.0*(w*w) - 8.0*w*x + 3.0*(x*x))/(w*w*w*w)) if (w > x) else (x))


def _RampIntegral(x, w):
    return ((0.0) if (x <= 0.0) else (((1.0/10.0))*(x*x*x*x)*(15.0*(w*w) - 16.0*w*x + 5.0*(x*x))/(w*w*w*w)) if (w > x) else (-(1.0/10.0)*(w*w) + ((1.0/2.0))*(x*x)))


def _Ramp_dx(x, w):
    return ((0.0) if (x <= 0.0) else ((x*x)*(18.0*(w*w) - 32.0*w*x + 15.0*(x*x))/(w*w*w*w)) if (w > x) else (1.0))


def _step(x):
    return 1.0 if x > 0.0 else 0.0


def _residual(t, y, yp, p, u, out):
    """Body of ``residual`` (plain Python)."""
    y_0 = y[0]
    y_1 = y[1]
    y_2 = y[2]
    y_3 = y[3]
    y_4 = y[4]
    y_5 = y[5]
    y_6 = y[6]
    y_7 = y[7]
    y_8 = y[8]
    y_9 = y[9]
    y_10 = y[10]
    y_11 = y[11]
    y_12 = y[12]
    yp_0 = yp[0]
    yp_3 = yp[3]
    yp_10 = yp[10]
    yp_11 = yp[11]
    yp_12 = yp[12]
    p_0 = p[0]
    p_1 = p[1]
    p_3 = p[3]
    p_4 = p[4]
    p_5 = p[5]
    p_6 = p[6]
    p_7 = p[7]
    p_8 = p[8]
    p_9 = p[9]
    p_10 = p[10]
    p_12 = p[12]
    p_14 = p[14]
    p_16 = p[16]
    p_17 = p[17]
    p_19 = p[19]
    p_21 = p[21]
    p_23 = p[23]
    p_24 = p[24]
    p_25 = p[25]
    p_26 = p[26]
    p_27 = p[27]
    p_28 = p[28]
    p_29 = p[29]
    p_30 = p[30]
    p_31 = p[31]
    p_32 = p[32]
    p_33 = p[33]
    p_34 = p[34]
    p_35 = p[35]
    p_36 = p[36]
    p_37 = p[37]
    p_38 = p[38]
    p_39 = p[39]
    p_40 = p[40]
    p_41 = p[41]
    p_42 = p[42]
    p_43 = p[43]
    p_44 = p[44]
    p_45 = p[45]
    p_46 = p[46]
    p_47 = p[47]
    p_48 = p[48]
    p_49 = p[49]
    p_50 = p[50]
    p_51 = p[51]
    p_52 = p[52]
    p_53 = p[53]
    p_54 = p[54]
    p_55 = p[55]
    p_56 = p[56]
    p_57 = p[57]
    p_58 = p[58]
    u_0 = u[0]
    out[0] = -yp_0 + y_3
    w0 = -p_3
    w1 = -p_9 - w0
    w2 = math.cos(y_0)
    w12 = -p_6 + p_9
    w10 = -p_5 + p_8
    w11 = (w10*w10)
    w13 = (w12*w12)
    w7 = -p_4 + p_7
    w9 = (w7*w7)
    w14 = w11 + w13 + w9
    w15 = math.sqrt(w14)
    w16 = (1.0/w15)
    w18 = math.cos(y_1)
    w8 = math.sin(y_1)
    w17 = w16*w8
    w19 = -w12*w16*w18 + w17*w7
    w20 = -w19
    w21 = y_2*w20 + w15*w20
    w3 = -p_1
    w4 = -p_7 - w3
    w5 = math.sin(y_0)
    w6 = w4*w5
    out[1] = p_6 + w0 + w1*w2 + w21 - w6
    w22 = w12*w17 + w16*w18*w7
    w23 = w1*w5 + w2*w4
    out[2] = y_2*w22 + p_4 + w15*w22 + w23 + w3
    w24 = -w23
    w26 = -w22
    w27 = y_2*w26 + w15*w26
    w25 = y_5*w20
    w28 = y_4*w27 + w25
    out[3] = y_3*w24 + w28
    w29 = -w1*w2 + w6
    w30 = -w29
    out[4] = y_5*w22 + y_4*w21 + y_3*w30
    w31 = p_14 + w3
    w32 = p_16 + w0
    w33 = (y_3*y_3)
    w34 = w32*w33
    w35 = -w31
    out[5] = p_10*p_0*(-w2*w31 - w32*w5) + p_10*(-w31*w34 - w34*w35) - y_8*w24 - y_9*w30 + yp_3*(p_12 + p_10*((w32*w32) + (w35*w35)))
    w113 = w12*w16
    w41 = (1.0/w14)
    w44 = w41*w9
    w45 = w11*w41
    w46 = w44 + w45
    w56 = (1.0/math.sqrt(w46))
    w57 = w44*w56 + w45*w56
    w58 = w56*w57
    w65 = w16*w7
    w66 = y_2*w65
    w47 = (1.0/w46)
    w48 = w13/(w14*w14)
    w49 = w47*w48
    w42 = w10*w41
    w43 = w42*w7
    w50 = w10*w49*w7 - w43*w47 + w43
    w68 = p_29 - p_5
    w51 = w44*w47
    w52 = w11*w47
    w53 = w48*w52
    w54 = w45 + w51 + w53
    w38 = -p_4
    w60 = p_28 + w38
    w67 = w54*w60
    w69 = -w50*w68 + w67
    w70 = -w58*w66 - w69
    w55 = w12*w42
    w59 = -w55*w58 + w55
    w61 = w59*w60
    w36 = -p_6
    w62 = p_30 + w36
    w63 = w50*w62
    w64 = w61 - w63
    w99 = w10*w16
    w72 = y_2*w12/w14**(3.0/2.0)
    w71 = w59*w68
    w73 = w52*w72
    w74 = w47*w72*w9 + w54*w62 - w71 + w73
    w114 = w113*w70 + w64*w99 + w65*w74
    w37 = p_23 + w36
    w39 = p_21 + w38
    w40 = -w39
    w75 = (y_4*y_4)
    w76 = w37*w75
    w111 = -w54*w62 + w71
    w91 = w12*w41*w7
    w92 = -w58*w91 + w91
    w98 = w44 + w45*w47 + w49*w9
    w94 = w13*w41
    w95 = (w57*w57) + w94
    w85 = y_4*w50*w68 - y_4*w67
    w77 = -y_4*w39 - y_4*w40
    w81 = y_2*w75
    w82 = -w51*w81 - w53*w81
    w80 = y_4*w59
    w93 = y_4*w61 - y_4*w63
    w86 = 2.0*y_5*y_4*w56
    w87 = w56*(w43*w56*w81 - w55*w86)
    w88 = -w11*w56*w72*w75 - w65*w86
    w89 = w56*w88
    w84 = 0.0
    w96 = y_4*w84
    w100 = y_4*w54*w85 + y_4*w77*w98 + w16*w7*w82 - w80*w93 - w87*w99 - w89*w91 - w92*w96
    w83 = w16*w82
    w78 = y_4*w50
    w79 = y_4*w54*w62 - y_4*w71
    w90 = w10*w83 - w55*w89 + w65*w87 + w77*w78 - w78*w85 + w79*w80 - w80*w84
    w97 = -y_4*w54*w79 + y_4*w77*w92 + w12*w83 + w57*w88 + w78*w93 - w95*w96
    h0 = (p_33*p_33)
    h1 = 3.141592653589793/4.0
    h2 = h1*(-(p_34*p_34) + h0)
    F_P1 = -y_5*p_36*(1.0/math.sqrt((y_5*y_5) + (p_46*p_46))) - y_5*p_37 + 3.141592653589793*h0*y_11/4.0 - h2*y_12
    w103 = y_2 - p_31 + w15
    w104 = -p_32 + w103
    w105 = y_5*p_40
    w106 = -w103
    w107 = (1.0/math.sqrt((y_2*y_2) + 2.0*y_2*w15 + w14))*(F_P1 - _Ramp(p_39*_Ramp(w104, p_41) + w105*_Fade(w104, p_41), 1.0) + _Ramp(p_39*_Ramp(w106, p_41) - w105*_Fade(w106, p_41), 1.0))
    w108 = y_2*w107 + w107*w15
    w109 = -w68
    w112 = -w60
    w110 = -w62
    w101 = w50*w75
    w102 = w101*w59
    out[6] = y_7*p_24*w114 + y_6*(p_19 + p_17*((w37*w37) + (w40*w40)) + p_25*(w50*w50) + p_26*(w54*w54) + p_27*(w59*w59) + p_24*((w64*w64) + (w70*w70) + (w74*w74))) + p_17*p_0*(-w18*w39 - w37*w8) + p_17*(-w39*w76 - w40*w76) + p_24*p_0*(-w111*(w18*w92 - w8*w98) - w56*w66*(w18*w57 + w56*w8*w91) + w64*(w18*w59 - w50*w8) - w69*(w18*w95 - w8*w92) - w73*w8) + p_24*(w100*w74 + w64*w90 + w70*w97) - y_8*w27 - y_9*w21 - w108*(w113*(w109*w50 - w112*w54 - w69) + w65*(-w109*w59 + w110*w54 - w111) + w99*(-w110*w50 + w112*w59 + w64)) + w50*(-p_26*w54*w59*w75 + p_27*w54*w59*w75) + w54*(p_25*w102 - p_27*w102) + w59*(-p_25*w101*w54 + p_26*w50*w54*w75)
    out[7] = y_7*p_24*(w46 + w94) + y_6*p_24*w114 + p_24*p_0*w20 + p_24*(w100*w65 + w113*w97 + w90*w99) - y_8*w20 - y_9*w22 - w108
    w115 = y_5*w26
    out[8] = y_7*w20 + y_4*w115 + y_4*(y_4*(y_2*w19 + w15*w19) + w115) + y_6*w27 + yp_3*w24 + w29*w33
    out[9] = y_7*w22 + y_4*w25 + y_4*w28 + y_6*w21 + yp_3*w30 + w24*w33
    h4 = (1.0/p_42)
    h3 = -y_10
    h11 = math.sqrt(2.0)
    h8 = (1.0/p_43)
    h12 = math.sqrt(h8)
    h13 = p_53*p_54*h11*h12
    h16 = 2.0*h13
    h6 = -h3 - y_11
    h7 = _Ramp(u_0, p_55) - _Ramp(u_0 - 1.0, p_55)
    h14 = p_56*h13
    h15 = h14*h7
    h9 = 2.0*h8*(p_56*p_56)*(p_53*p_53)*(p_54*p_54)
    h10 = h9*(h7*h7)
    h5 = (p_45*p_45)
    h17 = h16*h6*h7/(h15 + math.sqrt(h10 + 4.0*math.sqrt(h5 + (h6*h6))))
    h18 = -h3 - y_12
    h19 = _Ramp(-u_0, p_55) - _Ramp(-u_0 - 1.0, p_55)
    h22 = h16*h19
    h21 = h14*h19
    h20 = h9*(h19*h19)
    h23 = h18*h22/(h21 + math.sqrt(h20 + 4.0*math.sqrt((h18*h18) + h5)))
    out[10] = -p_49 + p_47*h4*yp_10 + p_51*_Ramp(-p_50 - p_44 - h3, p_52) + h17 + h23
    h28 = h0*h1
    h26 = p_57 - p_44
    h30 = -p_44 + y_11
    h24 = -y_12
    h25 = p_38*(h24 + y_11)
    h27 = y_2 - p_31 + math.sqrt(((-p_4 + p_7)*(-p_4 + p_7)) + ((-p_5 + p_8)*(-p_5 + p_8)) + ((-p_6 + p_9)*(-p_6 + p_9)))
    h29 = p_48 + p_35
    out[11] = y_5*h28 - p_58*_Ramp(-h26 - y_11, p_52) - h17 + h22*h30/(h21 + math.sqrt(h20 + 4.0*math.sqrt((h30*h30) + h5))) + h25 + h4*yp_11*(h27*h28 + h29)
    h31 = -p_44 - h24
    out[12] = -y_5*h2 - p_58*_Ramp(-h26 - y_12, p_52) + 2.0*p_53*p_54*h11*h12*h31*h7/(h15 + math.sqrt(h10 + 4.0*math.sqrt((h31*h31) + h5))) - h23 - h25 + h4*yp_12*(h2*(p_32 - h27) + h29)


@_intrinsic
def _residual_lowered(typingctx, t, y, yp, p, u, out):
    return nb.void(t, y, yp, p, u, out), _lowered('_residual')


@nb.njit(cache=True, error_model='numpy')
def residual(t, y, yp, p, u, out):
    """Residual F(t, y, yp, p, u) of the DAE F = 0, written into ``out``.



    State order (y, and y' for yp):
          0 theta [rad]
          1 P1_swing [rad] (algebraic)
          2 P1_stroke [m] (algebraic)
          3 theta_dot [rad/s]
          4 P1_swing_dot [rad/s] (algebraic)
          5 P1_stroke_dot [m/s] (algebraic)
          6 P1_swing_dot_acc [rad/s^2] (algebraic)
          7 P1_stroke_dot_acc [m/s^2] (algebraic)
          8 lambda_P1_x [N] (algebraic)
          9 lambda_P1_y [N] (algebraic)
         10 p_boom_pump [Pa]
         11 p_boom_A [Pa]
         12 p_boom_B [Pa]

    Parameter order (p):
          0 gravity [m/s^2]
          1 points.pivot.x [m]
          2 points.pivot.y [m]
          3 points.pivot.z [m]
          4 points.P1_barrel.x [m]
          5 points.P1_barrel.y [m]
          6 points.P1_barrel.z [m]
          7 points.P1_rod.x [m]
          8 points.P1_rod.y [m]
          9 points.P1_rod.z [m]
         10 bodies.V2.mass [kg]
         11 bodies.V2.inertia.xx [kg m^2]
         12 bodies.V2.inertia.yy [kg m^2]
         13 bodies.V2.inertia.zz [kg m^2]
         14 bodies.V2.cm.x [m]
         15 bodies.V2.cm.y [m]
         16 bodies.V2.cm.z [m]
         17 bodies.P1A.mass [kg]
         18 bodies.P1A.inertia.xx [kg m^2]
         19 bodies.P1A.inertia.yy [kg m^2]
         20 bodies.P1A.inertia.zz [kg m^2]
         21 bodies.P1A.cm.x [m]
         22 bodies.P1A.cm.y [m]
         23 bodies.P1A.cm.z [m]
         24 bodies.P1B.mass [kg]
         25 bodies.P1B.inertia.xx [kg m^2]
         26 bodies.P1B.inertia.yy [kg m^2]
         27 bodies.P1B.inertia.zz [kg m^2]
         28 bodies.P1B.cm.x [m]
         29 bodies.P1B.cm.y [m]
         30 bodies.P1B.cm.z [m]
         31 cylinders.P1.closed_length [m]
         32 cylinders.P1.stroke [m]
         33 cylinders.P1.bore [m]
         34 cylinders.P1.rod_diameter [m]
         35 cylinders.P1.dead_volume [m^3]
         36 cylinders.P1.friction [N]
         37 cylinders.P1.viscous [N s/m]
         38 cylinders.P1.leakage [m^3/(s Pa)]
         39 cylinders.stop_stiffness [N/m]
         40 cylinders.stop_damping [N s/m]
         41 cylinders.stop_width [m]
         42 fluid.bulk_modulus [Pa]
         43 fluid.density [kg/m^3]
         44 circuit.tank_pressure [Pa]
         45 circuit.pressure_floor [Pa]
         46 cylinders.friction_speed [m/s]
         47 circuit.boom.pump_volume [m^3]
         48 circuit.boom.line_volume [m^3]
         49 circuit.boom.pump_flow [m^3/s]
         50 circuit.boom.relief_pressure [Pa]
         51 circuit.boom.relief_gain [m^3/(s Pa)]
         52 circuit.boom.relief_width [Pa]
         53 circuit.boom.valve_area [m^2]
         54 circuit.boom.valve_discharge [1]
         55 circuit.boom.valve_width [1]
         56 circuit.boom.pipe_resistance [Pa s/m^3]
         57 circuit.boom.makeup_cracking [Pa]
         58 circuit.boom.makeup_gain [m^3/(s Pa)]

    Input order (u):
          0 valve_boom [1]
    """
    if y.shape[0] != 13 or yp.shape[0] != 13 or p.shape[0] != 59 or u.shape[0] != 1 or out.shape[0] != 13:
        raise ValueError('residual: array sizes differ from the orders in its docstring')
    _residual_lowered(t, y, yp, p, u, out)


def _outputs(t, y, yp, p, u, out):
    """Body of ``outputs`` (plain Python)."""
    y_0 = y[0]
    y_1 = y[1]
    y_2 = y[2]
    y_3 = y[3]
    y_4 = y[4]
    y_5 = y[5]
    y_10 = y[10]
    y_11 = y[11]
    y_12 = y[12]
    p_0 = p[0]
    p_1 = p[1]
    p_3 = p[3]
    p_4 = p[4]
    p_5 = p[5]
    p_6 = p[6]
    p_7 = p[7]
    p_8 = p[8]
    p_9 = p[9]
    p_10 = p[10]
    p_12 = p[12]
    p_14 = p[14]
    p_15 = p[15]
    p_16 = p[16]
    p_17 = p[17]
    p_19 = p[19]
    p_21 = p[21]
    p_22 = p[22]
    p_23 = p[23]
    p_24 = p[24]
    p_25 = p[25]
    p_26 = p[26]
    p_27 = p[27]
    p_28 = p[28]
    p_29 = p[29]
    p_30 = p[30]
    p_31 = p[31]
    p_32 = p[32]
    p_33 = p[33]
    p_34 = p[34]
    p_35 = p[35]
    p_36 = p[36]
    p_37 = p[37]
    p_39 = p[39]
    p_40 = p[40]
    p_41 = p[41]
    p_42 = p[42]
    p_43 = p[43]
    p_44 = p[44]
    p_45 = p[45]
    p_46 = p[46]
    p_47 = p[47]
    p_48 = p[48]
    p_49 = p[49]
    p_50 = p[50]
    p_51 = p[51]
    p_52 = p[52]
    p_53 = p[53]
    p_54 = p[54]
    p_55 = p[55]
    p_56 = p[56]
    p_57 = p[57]
    p_58 = p[58]
    u_0 = u[0]
    w65 = p_14 - p_1
    w76 = math.cos(y_0)
    w66 = p_16 - p_3
    w77 = math.sin(y_0)
    out[0] = p_1 + w65*w76 + w66*w77
    out[1] = p_15
    w78 = p_3 - w65*w77 + w66*w76
    out[2] = w78
    w79 = math.atan2(0.0, w76)
    out[3] = w79
    out[4] = math.asin(w77)
    out[5] = w79
    w32 = -p_4
    w33 = p_21 + w32
    w67 = math.cos(y_1)
    w34 = -p_6
    w35 = p_23 + w34
    w68 = math.sin(y_1)
    out[6] = p_4 + w33*w67 + w35*w68
    out[7] = p_22
    w69 = p_6 - w33*w68 + w35*w67
    out[8] = w69
    w80 = math.atan2(0.0, w67)
    out[9] = w80
    out[10] = math.asin(w68)
    out[11] = w80
    w0 = -p_4 + p_7
    w1 = (w0*w0)
    w2 = -p_5 + p_8
    w3 = (w2*w2)
    w4 = -p_6 + p_9
    w5 = (w4*w4)
    w6 = w1 + w3 + w5
    w7 = math.sqrt(w6)
    w45 = (1.0/w7)
    w46 = w0*w45
    w47 = w4*w45
    w38 = p_28 + w32
    w12 = (1.0/w6)
    w15 = w1*w12
    w16 = w12*w3
    w17 = w15 + w16
    w18 = (1.0/w17)
    w19 = w5/(w6*w6)
    w20 = w18*w19
    w52 = w1*w20 + w15 + w16*w18
    w27 = (1.0/math.sqrt(w17))
    w28 = w15*w27 + w16*w27
    w29 = w27*w28
    w50 = w0*w12*w4
    w51 = -w29*w50 + w50
    w73 = w51*w68
    w81 = w52*w67 + w73
    w40 = p_30 + w34
    w57 = w12*w5 + (w28*w28)
    w70 = w51*w67
    w42 = p_29 - p_5
    w13 = w12*w2
    w14 = w0*w13
    w21 = w0*w2*w20 - w14*w18 + w14
    w26 = w13*w4
    w30 = -w26*w29 + w26
    out[12] = y_2*(w46*w67 + w47*w68) + p_4 + w38*w81 + w40*(w57*w68 + w70) + w42*(w21*w67 + w30*w68)
    w48 = w2*w45
    w22 = w15*w18
    w23 = w18*w3
    w24 = w19*w23
    w25 = w16 + w22 + w24
    out[13] = y_2*w48 + p_5 + w21*w38 + w25*w42 + w30*w40
    w71 = -w52*w68 + w70
    w74 = w57*w67 - w73
    w72 = -w21*w68 + w30*w67
    w75 = y_2*(w4*w45*w67 - w46*w68) + p_6 + w38*w71 + w40*w74 + w42*w72
    out[14] = w75
    out[15] = math.atan2(w21, w81)
    out[16] = -math.asin(w71)
    out[17] = math.atan2(w72, w74)
    w8 = y_2 + w7
    out[18] = w8
    w9 = -p_31 + w8
    w10 = -w9
    w82 = y_5*p_40
    w11 = -p_32 + w9
    out[19] = _Ramp(p_39*_Ramp(w10, p_41) - w82*_Fade(w10, p_41), 1.0) - _Ramp(p_39*_Ramp(w11, p_41) + w82*_Fade(w11, p_41), 1.0)
    out[20] = y_0
    out[21] = p_49
    out[22] = y_10
    h4 = -y_10
    h5 = p_44 + h4
    out[23] = p_51*_Ramp(-p_50 - h5, p_52)
    h10 = -h4 - y_11
    h11 = _Ramp(u_0, p_55) - _Ramp(u_0 - 1.0, p_55)
    h6 = math.sqrt(2.0)
    h7 = (1.0/p_43)
    h8 = math.sqrt(h7)
    h14 = p_53*p_54*h6*h8
    h15 = p_56*h14
    h16 = h11*h15
    h12 = 2.0*h7*(p_56*p_56)*(p_53*p_53)*(p_54*p_54)
    h13 = h12*(h11*h11)
    h9 = (p_45*p_45)
    h17 = -p_44 + y_11
    h18 = _Ramp(-u_0, p_55) - _Ramp(-u_0 - 1.0, p_55)
    h21 = 2.0*h14
    h20 = h15*h18
    h19 = h12*(h18*h18)
    out[24] = 2.0*p_53*p_54*h10*h11*h6*h8/(h16 + math.sqrt(h13 + 4.0*math.sqrt((h10*h10) + h9))) - h17*h18*h21/(h20 + math.sqrt(h19 + 4.0*math.sqrt((h17*h17) + h9)))
    h22 = -h4 - y_12
    h23 = -p_44 + y_12
    out[25] = 2.0*p_53*p_54*h18*h22*h6*h8/(h20 + math.sqrt(h19 + 4.0*math.sqrt((h22*h22) + h9))) - h11*h21*h23/(h16 + math.sqrt(h13 + 4.0*math.sqrt((h23*h23) + h9)))
    h24 = p_57 - p_44
    out[26] = p_58*_Ramp(-h24 - y_11, p_52)
    out[27] = p_58*_Ramp(-h24 - y_12, p_52)
    out[28] = -p_49*h5
    out[29] = y_11
    out[30] = y_12
    h0 = (p_33*p_33)
    h1 = 3.141592653589793/4.0
    h2 = h1*(-(p_34*p_34) + h0)
    h3 = -y_5*p_36*(1.0/math.sqrt((y_5*y_5) + (p_46*p_46))) - y_5*p_37 + 3.141592653589793*h0*y_11/4.0 - h2*y_12
    out[31] = h3
    w31 = (y_4*y_4)
    w39 = y_4*w38
    w41 = -y_4*w21*w40 + w30*w39
    w49 = w41*w48
    w36 = 0.0
    w37 = 0.0
    w43 = y_4*w21*w42 - w25*w39
    w44 = y_4*w25*w40 - y_4*w30*w42
    w60 = w31*(y_2*y_2)
    w53 = y_2*y_4
    w63 = w27*w41
    w62 = w27*w44
    w54 = w4*w53/w6**(3.0/2.0)
    w55 = w23*w54
    w56 = y_5*w46 + w1*w18*w54 + w55
    w58 = w46*w53
    w59 = y_5*w4*w45 - w29*w58
    w61 = w27*w58
    w64 = (y_3*y_3)
    E_mech = y_4*(y_4*p_25*(w21*w21) + y_4*p_26*(w25*w25) + y_4*p_27*(w30*w30))/2.0 + p_19*w31/2.0 + p_17*p_0*w69 + p_17*(w31*(w33*w33) + w31*(w35*w35))/2.0 + p_24*p_0*w75 + p_24*((y_5*y_5) + y_5*w49 + y_5*(w36*w46 + w37*w47) + y_5*(w43*w47 + w44*w46 + w49) + w22*w60 + w24*w60 - w26*w27*w53*(w46*w63 - w48*w62) + (w36*w36) + w36*w55 + w36*w56 + w36*(w21*w41 + w43*w51 + w44*w52) + (w37*w37) + w37*w59 + w37*(w30*w41 + w43*w57 + w44*w51) + (w41*w41) + w41*(w21*w36 + w30*w37) + (w43*w43) + w43*w59 + w43*(w36*w51 + w37*w57) + (w44*w44) + w44*w56 + w44*(w36*w52 + w37*w51) - w61*(-w27*w36*w50 + w28*w37) - w61*(-w26*w63 + w28*w43 - w50*w62))/2.0 + p_12*w64/2.0 + p_10*p_0*w78 + p_10*(w64*(w65*w65) + w64*(w66*w66))/2.0 + p_39*_RampIntegral(w10, p_41) + p_39*_RampIntegral(w11, p_41)
    h25 = (1.0/p_42)
    h26 = h25*y_10
    h28 = y_2 - p_31 + math.sqrt(((-p_4 + p_7)*(-p_4 + p_7)) + ((-p_5 + p_8)*(-p_5 + p_8)) + ((-p_6 + p_9)*(-p_6 + p_9)))
    h29 = p_48 + p_35
    h30 = h25*y_12
    h27 = h25*y_11
    out[32] = E_mech + p_47*p_42*(-h26 + math.exp(h26) - 1.0) + p_42*(h2*(p_32 - h28) + h29)*(-h30 + math.exp(h30) - 1.0) + p_42*(h0*h1*h28 + h29)*(-h27 + math.exp(h27) - 1.0)


@_intrinsic
def _outputs_lowered(typingctx, t, y, yp, p, u, out):
    return nb.void(t, y, yp, p, u, out), _lowered('_outputs')


@nb.njit(cache=True, error_model='numpy')
def outputs(t, y, yp, p, u, out):
    """Named output channels (see OUTPUT_NAMES), written into ``out`` (orders as in ``residual``)."""
    if y.shape[0] != 13 or yp.shape[0] != 13 or p.shape[0] != 59 or u.shape[0] != 1 or out.shape[0] != 33:
        raise ValueError('outputs: array sizes differ from the orders in its docstring')
    _outputs_lowered(t, y, yp, p, u, out)


def _iteration_matrix_1(t, y, yp, p, u, c, out, s):
    """Body of part 1 of ``iteration_matrix`` (plain Python): structurally non-zero entries of
    the row-major (n, n) matrix ``out`` (flat); ``s`` passes values between the parts."""
    y_0 = y[0]
    y_1 = y[1]
    y_2 = y[2]
    y_3 = y[3]
    y_4 = y[4]
    y_5 = y[5]
    y_6 = y[6]
    y_7 = y[7]
    y_8 = y[8]
    y_9 = y[9]
    y_10 = y[10]
    y_11 = y[11]
    y_12 = y[12]
    yp_3 = yp[3]
    yp_11 = yp[11]
    yp_12 = yp[12]
    p_0 = p[0]
    p_1 = p[1]
    p_3 = p[3]
    p_4 = p[4]
    p_5 = p[5]
    p_6 = p[6]
    p_7 = p[7]
    p_8 = p[8]
    p_9 = p[9]
    p_10 = p[10]
    p_12 = p[12]
    p_14 = p[14]
    p_16 = p[16]
    p_17 = p[17]
    p_19 = p[19]
    p_21 = p[21]
    p_23 = p[23]
    p_24 = p[24]
    p_25 = p[25]
    p_26 = p[26]
    p_27 = p[27]
    p_28 = p[28]
    p_29 = p[29]
    p_30 = p[30]
    p_31 = p[31]
    p_32 = p[32]
    p_33 = p[33]
    p_34 = p[34]
    p_35 = p[35]
    p_36 = p[36]
    p_37 = p[37]
    p_38 = p[38]
    p_39 = p[39]
    p_40 = p[40]
    p_41 = p[41]
    p_42 = p[42]
    p_43 = p[43]
    p_44 = p[44]
    p_45 = p[45]
    p_46 = p[46]
    p_47 = p[47]
    p_48 = p[48]
    p_50 = p[50]
    p_51 = p[51]
    p_52 = p[52]
    p_53 = p[53]
    p_54 = p[54]
    p_55 = p[55]
    p_56 = p[56]
    p_57 = p[57]
    p_58 = p[58]
    u_0 = u[0]
    out[0] = -c
    out[3] = 1.0
    w0 = -p_3
    w1 = -p_9 - w0
    d_w2__0 = -math.sin(y_0)
    w3 = -p_1
    w4 = -p_7 - w3
    d_w5__0 = math.cos(y_0)
    d_w6__0 = w4*d_w5__0
    out[13] = w1*d_w2__0 - d_w6__0
    w10 = -p_5 + p_8
    w11 = (w10*w10)
    w12 = -p_6 + p_9
    w13 = (w12*w12)
    w7 = -p_4 + p_7
    w9 = (w7*w7)
    w14 = w11 + w13 + w9
    w15 = math.sqrt(w14)
    c0 = y_2 + w15
    w16 = (1.0/w15)
    d_w8__1 = math.cos(y_1)
    d_w17__1 = w16*d_w8__1
    d_w18__1 = -math.sin(y_1)
    d_w19__1 = w7*d_w17__1 - w12*w16*d_w18__1
    d_w20__1 = -d_w19__1
    d_w21__1 = c0*d_w20__1
    out[14] = d_w21__1
    w18 = math.cos(y_1)
    w8 = math.sin(y_1)
    w17 = w16*w8
    w19 = -w12*w16*w18 + w17*w7
    w20 = -w19
    d_w21__2 = w20
    out[15] = d_w21__2
    d_w23__0 = w4*d_w2__0 + w1*d_w5__0
    out[26] = d_w23__0
    c1 = w16*w7
    d_w22__1 = w12*d_w17__1 + c1*d_w18__1
    out[27] = c0*d_w22__1
    w22 = w12*w17 + w16*w18*w7
    out[28] = w22
    d_w24__0 = -d_w23__0
    out[39] = y_3*d_w24__0
    d_w25__1 = y_5*d_w20__1
    d_w26__1 = -d_w22__1
    d_w27__1 = c0*d_w26__1
    d_w28__1 = d_w25__1 + y_4*d_w27__1
    out[40] = d_w28__1
    w26 = -w22
    d_w27__2 = w26
    d_w28__2 = y_4*d_w27__2
    out[41] = d_w28__2
    w5 = math.sin(y_0)
    w2 = math.cos(y_0)
    w23 = w1*w5 + w2*w4
    w24 = -w23
    out[42] = w24
    w27 = y_2*w26 + w15*w26
    d_w28__4 = w27
    out[43] = d_w28__4
    d_w25__5 = w20
    out[44] = d_w25__5
    d_w29__0 = -w1*d_w2__0 + d_w6__0
    d_w30__0 = -d_w29__0
    out[52] = y_3*d_w30__0
    out[53] = y_4*d_w21__1 + y_5*d_w22__1
    out[54] = y_4*d_w21__2
    w6 = w4*w5
    w29 = -w1*w2 + w6
    w30 = -w29
    out[55] = w30
    w21 = y_2*w20 + w15*w20
    out[56] = w21
    out[57] = w22
    w31 = p_14 + w3
    c15 = p_10*w31
    c16 = -y_8
    c17 = -y_9
    w32 = p_16 + w0
    out[65] = -c15*p_0*d_w2__0 + c16*d_w24__0 + c17*d_w30__0 - p_10*p_0*w32*d_w5__0
    w35 = -w31
    d_w33__3 = 2.0*y_3
    d_w34__3 = w32*d_w33__3
    out[68] = (p_12 + p_10*((w32*w32) + (w35*w35)))*c - (p_10*w35 + c15)*d_w34__3
    out[73] = -w24
    out[74] = -w30
    w41 = (1.0/w14)
    w42 = w10*w41
    w55 = w12*w42
    w44 = w41*w9
    w45 = w11*w41
    w46 = w44 + w45
    w56 = (1.0/math.sqrt(w46))
    w57 = w44*w56 + w45*w56
    w58 = w56*w57
    w59 = -w55*w58 + w55
    w38 = -p_4
    w60 = p_28 + w38
    w61 = w59*w60
    w47 = (1.0/w46)
    w48 = w13/(w14*w14)
    w49 = w47*w48
    w43 = w42*w7
    w50 = w10*w49*w7 - w43*w47 + w43
    w36 = -p_6
    w62 = p_30 + w36
    w63 = w50*w62
    w64 = w61 - w63
    w39 = p_21 + w38
    c22 = p_17*w39
    c23 = p_24*p_0
    w51 = w44*w47
    w52 = w11*w47
    w53 = w48*w52
    w54 = w45 + w51 + w53
    w68 = p_29 - p_5
    w71 = w59*w68
    w111 = -w54*w62 + w71
    w91 = w12*w41*w7
    w92 = -w58*w91 + w91
    w67 = w54*w60
    w69 = -w50*w68 + w67
    w94 = w13*w41
    w95 = (w57*w57) + w94
    c24 = c23*w56
    w65 = w16*w7
    w66 = y_2*w65
    w37 = p_23 + w36
    w98 = w44 + w45*w47 + w49*w9
    c3 = (w56*w56)
    w72 = y_2*w12/w14**(3.0/2.0)
    w73 = w52*w72
    c27 = p_24*w64
    out[79] = -(-p_24*p_0*w59*w64 + c22*p_0 + c23*w111*w92 + c23*w69*w95 + c24*w57*w66)*d_w18__1 + c17*d_w21__1 + c16*d_w27__1 - (p_17*p_0*w37 - p_24*p_0*w111*w98 - p_24*p_0*w69*w92 + c23*c3*w66*w91 + c23*w73 + c27*p_0*w50)*d_w8__1
    w74 = w47*w72*w9 + w54*w62 - w71 + w73
    c19 = p_24*w74
    k0 = -w51 - w53
    w75 = (y_4*y_4)
    d_w81__2 = w75
    d_w82__2 = k0*d_w81__2
    w99 = w10*w16
    k1 = c3*w43
    d_w87__2 = k1*d_w81__2
    c4 = w11*w56
    d_w72__2 = w12/w14**(3.0/2.0)
    d_w88__2 = -c4*w75*d_w72__2
    d_w89__2 = w56*d_w88__2
    d_w100__2 = c1*d_w82__2 - w99*d_w87__2 - w91*d_w89__2
    w113 = w12*w16
    w109 = -w68
    w112 = -w60
    w110 = -w62
    k3 = -w113*(w109*w50 - w112*w54 - w69) - w65*(-w109*w59 + w110*w54 - w111) - w99*(-w110*w50 + w112*w59 + w64)
    h0 = (p_33*p_33)
    h1 = 3.141592653589793/4.0
    h2 = h1*(-(p_34*p_34) + h0)
    F_P1 = -y_5*p_36*(1.0/math.sqrt((y_5*y_5) + (p_46*p_46))) - y_5*p_37 + 3.141592653589793*h0*y_11/4.0 - h2*y_12
    w103 = y_2 - p_31 + w15
    w104 = -p_32 + w103
    w105 = y_5*p_40
    w106 = -w103
    w107 = (1.0/math.sqrt((y_2*y_2) + 2.0*y_2*w15 + w14))*(F_P1 - _Ramp(p_39*_Ramp(w104, p_41) + w105*_Fade(w104, p_41), 1.0) + _Ramp(p_39*_Ramp(w106, p_41) - w105*_Fade(w106, p_41), 1.0))
    c10 = _Fade(w106, p_41)
    c11 = -c10*w105 + p_39*_Ramp(w106, p_41)
    c8 = _Fade(w104, p_41)
    c9 = c8*w105 + p_39*_Ramp(w104, p_41)
    c6 = (y_2*y_2) + 2.0*y_2*w15 + w14
    c12 = (F_P1 + _Ramp(c11, 1.0) - _Ramp(c9, 1.0))/c6**(3.0/2.0)
    c7 = (1.0/math.sqrt(c6))
    c13 = c7*_Ramp_dx(c9, 1.0)
    c14 = c7*_Ramp_dx(c11, 1.0)
    d_w106__2 = -1.0
    d_w107__2 = -(y_2*c12 + c12*w15) - (c13*p_39*_Ramp_dx(w104, p_41) + c13*w105*_Fade_dx(w104, p_41)) + (c14*p_39*_Ramp_dx(w106, p_41) - c14*w105*_Fade_dx(w106, p_41))*d_w106__2
    d_w108__2 = w107 + c0*d_w107__2
    d_w66__2 = w65
    d_w70__2 = -w58*d_w66__2
    d_w73__2 = w52*d_w72__2
    d_w74__2 = w47*w9*d_w72__2 + d_w73__2
    d_w114__2 = w113*d_w70__2 + w65*d_w74__2
    w79 = y_4*w54*w62 - y_4*w71
    w40 = -w39
    w77 = -y_4*w39 - y_4*w40
    w81 = y_2*w75
    w82 = -w51*w81 - w53*w81
    w83 = w16*w82
    w86 = 2.0*y_5*y_4*w56
    w88 = -w11*w56*w72*w75 - w65*w86
    w78 = y_4*w50
    w93 = y_4*w61 - y_4*w63
    w84 = 0.0
    w96 = y_4*w84
    w97 = -y_4*w54*w79 + y_4*w77*w92 + w12*w83 + w57*w88 + w78*w93 - w95*w96
    w70 = -w58*w66 - w69
    c25 = p_24*w70
    c26 = 2.0*y_6
    w85 = y_4*w50*w68 - y_4*w67
    w80 = y_4*w59
    w87 = w56*(w43*w56*w81 - w55*w86)
    w89 = w56*w88
    w100 = y_4*w54*w85 + y_4*w77*w98 + w16*w7*w82 - w80*w93 - w87*w99 - w89*w91 - w92*w96
    d_w83__2 = w16*d_w82__2
    d_w90__2 = w10*d_w83__2 + w65*d_w87__2 - w55*d_w89__2
    d_w97__2 = w12*d_w83__2 + w57*d_w88__2
    out[80] = c19*d_w100__2 + k3*d_w108__2 + y_7*p_24*d_w114__2 + c17*d_w21__2 + c16*d_w27__2 - c24*(w18*w57 + w56*w8*w91)*d_w66__2 + (p_24*w97 + c25*c26)*d_w70__2 - c23*w8*d_w73__2 + (p_24*w100 + c19*c26)*d_w74__2 + c27*d_w90__2 + c25*d_w97__2
    d_w77__4 = -(w39 + w40)
    d_w80__4 = w59
    c2 = 2.0*y_4
    d_w75__4 = c2
    d_w81__4 = y_2*d_w75__4
    d_w82__4 = k0*d_w81__4
    c5 = y_4*w54
    d_w85__4 = w50*w68 - w67
    k2 = -w55*w56
    d_w86__4 = 2.0*y_5*w56
    d_w87__4 = k1*d_w81__4 + k2*d_w86__4
    d_w88__4 = -c4*w72*d_w75__4 - w65*d_w86__4
    d_w89__4 = w56*d_w88__4
    d_w93__4 = w61 - w63
    d_w96__4 = w84
    d_w100__4 = w54*w85 + w77*w98 + y_4*w98*d_w77__4 - w93*d_w80__4 + c1*d_w82__4 + c5*d_w85__4 - w99*d_w87__4 - w91*d_w89__4 - w80*d_w93__4 - w92*d_w96__4
    c20 = p_25*w54
    d_w101__4 = w50*d_w75__4
    c21 = p_27*w54
    d_w102__4 = w59*d_w101__4
    d_w76__4 = w37*d_w75__4
    d_w78__4 = w50
    d_w79__4 = w54*w62 - w71
    d_w83__4 = w16*d_w82__4
    d_w90__4 = w78*d_w77__4 + (w77 - w85)*d_w78__4 + w80*d_w79__4 + (w79 - w84)*d_w80__4 + w10*d_w83__4 - w78*d_w85__4 + w65*d_w87__4 - w55*d_w89__4
    d_w97__4 = -(w54*w79 - w77*w92) + y_4*w92*d_w77__4 + w93*d_w78__4 - c5*d_w79__4 + w12*d_w83__4 + w57*d_w88__4 + w78*d_w93__4 - w95*d_w96__4
    out[82] = c19*d_w100__4 - c20*w59*d_w101__4 + (c20 - c21)*d_w102__4 + c21*w50*w59*d_w75__4 - (p_17*w40 + c22)*d_w76__4 + c27*d_w90__4 + c25*d_w97__4
    d_w86__5 = c2*w56
    d_w87__5 = k2*d_w86__5
    d_w88__5 = -w65*d_w86__5
    d_w89__5 = w56*d_w88__5
    d_w100__5 = -w99*d_w87__5 - w91*d_w89__5
    d_w105__5 = p_40
    d_w107__5 = -(c10*c14 + c13*c8)*d_w105__5
    d_w108__5 = c0*d_w107__5
    d_w90__5 = w65*d_w87__5 - w55*d_w89__5
    d_w97__5 = w57*d_w88__5
    d_w107__F_P1 = c7
    d_w108__F_P1 = c0*d_w107__F_P1
    dres_6__F_P1 = k3*d_w108__F_P1
    hc9 = (y_5*y_5)
    hc10 = (p_46*p_46) + hc9
    d_F_P1__5 = -(p_36*(1.0/math.sqrt(hc10)) - p_36*hc9/hc10**(3.0/2.0) + p_37)
    out[83] = c19*d_w100__5 + k3*d_w108__5 + c27*d_w90__5 + c25*d_w97__5 + dres_6__F_P1*d_F_P1__5
    out[84] = p_19 + p_17*((w37*w37) + (w40*w40)) + p_25*(w50*w50) + p_26*(w54*w54) + p_27*(w59*w59) + p_24*((w64*w64) + (w70*w70) + (w74*w74))
    w114 = w113*w70 + w64*w99 + w65*w74
    c18 = p_24*w114
    out[85] = c18
    out[86] = -w27
    out[87] = -w21
    d_F_P1__11 = 3.141592653589793*h0/4.0
    out[89] = dres_6__F_P1*d_F_P1__11
    hc11 = -h2
    d_F_P1__12 = hc11
    out[90] = dres_6__F_P1*d_F_P1__12
    out[92] = (c16 + c23)*d_w20__1 + c17*d_w22__1
    k4 = p_24*w65
    k5 = p_24*w99
    k6 = p_24*w113
    out[93] = k4*d_w100__2 - d_w108__2 + y_6*p_24*d_w114__2 + k5*d_w90__2 + k6*d_w97__2
    out[95] = k4*d_w100__4 + k5*d_w90__4 + k6*d_w97__4
    dres_7__F_P1 = -d_w108__F_P1
    out[96] = k4*d_w100__5 - d_w108__5 + k5*d_w90__5 + k6*d_w97__5 + dres_7__F_P1*d_F_P1__5
    out[97] = c18
    out[98] = p_24*(w46 + w94)
    out[99] = -w20
    out[100] = -w22
    out[102] = dres_7__F_P1*d_F_P1__11
    out[103] = dres_7__F_P1*d_F_P1__12
    w33 = (y_3*y_3)
    out[104] = yp_3*d_w24__0 + w33*d_w29__0
    d_w115__1 = y_5*d_w26__1
    c28 = (y_4*y_4)
    out[105] = c2*d_w115__1 + (y_2*c28 + c28*w15)*d_w19__1 + y_7*d_w20__1 + y_6*d_w27__1
    out[106] = c28*w19 + y_6*d_w27__2
    out[107] = w24*c + w29*d_w33__3
    w115 = y_5*w26
    out[108] = c2*(y_2*w19 + w15*w19) + 2.0*w115
    d_w115__5 = w26
    out[109] = c2*d_w115__5
    out[110] = w27
    out[111] = w20
    out[117] = w33*d_w24__0 + yp_3*d_w30__0
    out[118] = y_6*d_w21__1 + y_7*d_w22__1 + y_4*d_w25__1 + y_4*d_w28__1
    out[119] = y_6*d_w21__2 + y_4*d_w28__2
    out[120] = w30*c + w24*d_w33__3
    w25 = y_5*w20
    w28 = y_4*w27 + w25
    out[121] = w25 + w28 + y_4*d_w28__4
    out[122] = y_4*d_w25__5 + y_4*d_w25__5
    out[123] = w21
    out[124] = w22
    h11 = math.sqrt(2.0)
    h8 = (1.0/p_43)
    h12 = math.sqrt(h8)
    h13 = p_53*p_54*h11*h12
    h16 = 2.0*h13
    h7 = _Ramp(u_0, p_55) - _Ramp(u_0 - 1.0, p_55)
    h3 = -y_10
    h6 = -h3 - y_11
    hc0 = (h6*h6)
    h5 = (p_45*p_45)
    hc1 = math.sqrt(h5 + hc0)
    h9 = 2.0*h8*(p_56*p_56)*(p_53*p_53)*(p_54*p_54)
    h10 = h9*(h7*h7)
    hc2 = math.sqrt(h10 + 4.0*hc1)
    h14 = p_56*h13
    h15 = h14*h7
    hc3 = h15 + hc2
    hk0 = -2.0*h16*h7*hc0/(hc1*hc2*(hc3*hc3)) + h16*h7/hc3
    d_h3__10 = -1.0
    d_h6__10 = -d_h3__10
    d_h17__10 = hk0*d_h6__10
    h19 = _Ramp(-u_0, p_55) - _Ramp(-u_0 - 1.0, p_55)
    h22 = h16*h19
    h21 = h14*h19
    h20 = h9*(h19*h19)
    h18 = -h3 - y_12
    hc4 = (h18*h18)
    hc5 = math.sqrt(h5 + hc4)
    hc6 = math.sqrt(h20 + 4.0*hc5)
    hc7 = h21 + hc6
    hc8 = 2.0*h22
    hk1 = h22/hc7 - hc4*hc8/(hc5*hc6*(hc7*hc7))
    d_h18__10 = -d_h3__10
    d_h23__10 = hk1*d_h18__10
    h4 = (1.0/p_42)
    out[140] = d_h17__10 + d_h23__10 - p_51*_Ramp_dx(-p_50 - p_44 - h3, p_52)*d_h3__10 + p_47*h4*c
    d_h6__11 = -1.0
    d_h17__11 = hk0*d_h6__11
    out[141] = d_h17__11
    d_h18__12 = -1.0
    d_h23__12 = hk1*d_h18__12
    out[142] = d_h23__12
    h28 = h0*h1
    out[145] = h28*h4*yp_11
    out[148] = h28
    out[153] = -d_h17__10
    d_h25__11 = p_38
    h30 = -p_44 + y_11
    hc12 = (h30*h30)
    hc13 = math.sqrt(h5 + hc12)
    hc14 = math.sqrt(h20 + 4.0*hc13)
    hc15 = h21 + hc14
    h26 = p_57 - p_44
    h27 = y_2 - p_31 + math.sqrt(((-p_4 + p_7)*(-p_4 + p_7)) + ((-p_5 + p_8)*(-p_5 + p_8)) + ((-p_6 + p_9)*(-p_6 + p_9)))
    h29 = p_48 + p_35
    out[154] = -d_h17__11 + d_h25__11 + (h22/hc15 - hc12*hc8/(hc13*hc14*(hc15*hc15))) + p_58*_Ramp_dx(-h26 - y_11, p_52) + h4*(h27*h28 + h29)*c
    d_h24__12 = -1.0
    d_h25__12 = p_38*d_h24__12
    out[155] = d_h25__12
    out[158] = -h2*h4*yp_12
    out[161] = hc11
    out[166] = -d_h23__10
    out[167] = -d_h25__11
    h24 = -y_12
    h31 = -p_44 - h24
    hc16 = (h31*h31)
    hc17 = math.sqrt(h5 + hc16)
    hc18 = math.sqrt(h10 + 4.0*hc17)
    hc19 = h15 + hc18
    d_h31__12 = -d_h24__12
    out[168] = -d_h23__12 - d_h25__12 - (4.0*p_53*p_54*h11*h12*h7*hc16/(hc17*hc18*(hc19*hc19)) - 2.0*p_53*p_54*h11*h12*h7/hc19)*d_h31__12 + p_58*_Ramp_dx(-h26 - y_12, p_52) + h4*(h2*(p_32 - h27) + h29)*c


@_intrinsic
def _iteration_matrix_1_lowered(typingctx, t, y, yp, p, u, c, out, s):
    return nb.void(t, y, yp, p, u, c, out, s), _lowered('_iteration_matrix_1')


@nb.njit(cache=True, error_model='numpy')
def iteration_matrix_1(t, y, yp, p, u, c, out, s):
    """Part 1 of ``iteration_matrix``: zero-fills ``out``, then writes its entries (arguments as there;
    ``s``: scratch array of N_SLOTS values passed from part 1 to part 2)."""
    if y.shape[0] != 13 or yp.shape[0] != 13 or p.shape[0] != 59 or u.shape[0] != 1 or out.shape[0] != 13 or out.shape[1] != 13 or s.shape[0] != 1:
        raise ValueError('iteration_matrix_1: array sizes differ from the orders in its docstring')
    flat = out.reshape(-1)
    flat[:] = 0.0
    _iteration_matrix_1_lowered(t, y, yp, p, u, c, flat, s)


N_SLOTS = 1


def iteration_matrix(t, y, yp, p, u, c, out):
    """Iteration matrix dF/dy + c dF/dyp (forward-mode derivative of ``residual``, exact,
    accumulated only where it is structurally non-zero), written into the C-contiguous
    (n, n) array ``out`` (orders as in ``residual``).  A Python function calling the jitted
    parts (one jitted caller would make numba compile them twice)."""
    s = np.empty(N_SLOTS)
    iteration_matrix_1(t, y, yp, p, u, c, out, s)


# jitted function -> its signature
SIGNATURES = {
    'residual': nb.void(_f, _in, _in, _in, _in, _out),
    'outputs': nb.void(_f, _in, _in, _in, _in, _out),
    'iteration_matrix_1': nb.void(_f, _in, _in, _in, _in, _f, _out2, _out),
}
# functions one process can compile while another compiles the next group
COMPILE_GROUPS = (('residual', 'outputs', 'iteration_matrix_1'),)


def compile_functions(names=None):
    """Compile the jitted functions ``names`` (default: all) for their signatures in
    SIGNATURES, or load them from numba's cache; afterwards they take no other argument
    types (arrays of float64 only; read-only or writable).  The runtime calls this (see
    dualsteer.runtime.model), in two processes at once when numba's cache is empty."""
    for name in SIGNATURES if names is None else names:
        function = globals()[name]
        if not function.signatures:
            function.compile(SIGNATURES[name])
            function.disable_compile()


STATE_NAMES = ('theta', 'P1_swing', 'P1_stroke', 'theta_dot', 'P1_swing_dot', 'P1_stroke_dot', 'P1_swing_dot_acc', 'P1_stroke_dot_acc', 'lambda_P1_x', 'lambda_P1_y', 'p_boom_pump', 'p_boom_A', 'p_boom_B')
PARAMETER_NAMES = ('gravity', 'points.pivot.x', 'points.pivot.y', 'points.pivot.z', 'points.P1_barrel.x', 'points.P1_barrel.y', 'points.P1_barrel.z', 'points.P1_rod.x', 'points.P1_rod.y', 'points.P1_rod.z', 'bodies.V2.mass', 'bodies.V2.inertia.xx', 'bodies.V2.inertia.yy', 'bodies.V2.inertia.zz', 'bodies.V2.cm.x', 'bodies.V2.cm.y', 'bodies.V2.cm.z', 'bodies.P1A.mass', 'bodies.P1A.inertia.xx', 'bodies.P1A.inertia.yy', 'bodies.P1A.inertia.zz', 'bodies.P1A.cm.x', 'bodies.P1A.cm.y', 'bodies.P1A.cm.z', 'bodies.P1B.mass', 'bodies.P1B.inertia.xx', 'bodies.P1B.inertia.yy', 'bodies.P1B.inertia.zz', 'bodies.P1B.cm.x', 'bodies.P1B.cm.y', 'bodies.P1B.cm.z', 'cylinders.P1.closed_length', 'cylinders.P1.stroke', 'cylinders.P1.bore', 'cylinders.P1.rod_diameter', 'cylinders.P1.dead_volume', 'cylinders.P1.friction', 'cylinders.P1.viscous', 'cylinders.P1.leakage', 'cylinders.stop_stiffness', 'cylinders.stop_damping', 'cylinders.stop_width', 'fluid.bulk_modulus', 'fluid.density', 'circuit.tank_pressure', 'circuit.pressure_floor', 'cylinders.friction_speed', 'circuit.boom.pump_volume', 'circuit.boom.line_volume', 'circuit.boom.pump_flow', 'circuit.boom.relief_pressure', 'circuit.boom.relief_gain', 'circuit.boom.relief_width', 'circuit.boom.valve_area', 'circuit.boom.valve_discharge', 'circuit.boom.valve_width', 'circuit.boom.pipe_resistance', 'circuit.boom.makeup_cracking', 'circuit.boom.makeup_gain')
INPUT_NAMES = ('valve_boom',)
OUTPUT_NAMES = ('V2.x', 'V2.y', 'V2.z', 'V2.yaw', 'V2.pitch', 'V2.roll', 'P1A.x', 'P1A.y', 'P1A.z', 'P1A.yaw', 'P1A.pitch', 'P1A.roll', 'P1B.x', 'P1B.y', 'P1B.z', 'P1B.yaw', 'P1B.pitch', 'P1B.roll', 'cyl_P1', 'stop_P1', 'theta', 'Q_boom_pump', 'p_boom_pump', 'Q_boom_relief', 'Q_boom_A', 'Q_boom_B', 'Q_boom_makeup_A', 'Q_boom_makeup_B', 'P_pumps', 'p_P1_A', 'p_P1_B', 'F_P1', 'E')
