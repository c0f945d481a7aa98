# dualsteer-generated model=toy source-hash=a1febf7adc6180f444e3 sympy=1.14.0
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
from numba.extending import intrinsic as _intrinsic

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
    w116 = w12*w16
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
    w117 = w116*w70 + w64*w99 + w65*w74
    w37 = p_23 + w36
    w39 = p_21 + w38
    w40 = -w39
    w75 = (y_4*y_4)
    w76 = w37*w75
    w114 = -w54*w62 + w71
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
    w106 = (p_33*p_33)
    w107 = 3.141592653589793/4.0
    w108 = w107*(-(p_34*p_34) + w106)
    w103 = y_2 - p_31 + w15
    w104 = -w103
    w105 = y_5*p_40
    w109 = -p_32 + w103
    w110 = (1.0/math.sqrt((y_2*y_2) + 2.0*y_2*w15 + w14))*(-y_5*p_36*(1.0/math.sqrt((y_5*y_5) + (p_46*p_46))) - y_5*p_37 + 3.141592653589793*y_11*w106/4.0 - y_12*w108 + _Ramp(p_39*_Ramp(w104, p_41) - w105*_Fade(w104, p_41), 1.0) - _Ramp(p_39*_Ramp(w109, p_41) + w105*_Fade(w109, p_41), 1.0))
    w111 = y_2*w110 + w110*w15
    w112 = -w68
    w115 = -w60
    w113 = -w62
    w101 = w50*w75
    w102 = w101*w59
    out[6] = y_7*p_24*w117 + y_6*(p_19 + p_17*((w37*w37) + (w40*w40)) + p_25*(w50*w50) + p_26*(w54*w54) + p_27*(w59*w59) + p_24*((w64*w64) + (w70*w70) + (w74*w74))) + p_17*p_0*(-w18*w39 - w37*w8) + p_17*(-w39*w76 - w40*w76) + p_24*p_0*(-w114*(w18*w92 - w8*w98) - w56*w66*(w18*w57 + w56*w8*w91) + w64*(w18*w59 - w50*w8) - w69*(w18*w95 - w8*w92) - w73*w8) + p_24*(w100*w74 + w64*w90 + w70*w97) - y_8*w27 - y_9*w21 - w111*(w116*(w112*w50 - w115*w54 - w69) + w65*(-w112*w59 + w113*w54 - w114) + w99*(-w113*w50 + w115*w59 + w64)) + w50*(-p_26*w54*w59*w75 + p_27*w54*w59*w75) + w54*(p_25*w102 - p_27*w102) + w59*(-p_25*w101*w54 + p_26*w50*w54*w75)
    out[7] = y_7*p_24*(w46 + w94) + y_6*p_24*w117 + p_24*p_0*w20 + p_24*(w100*w65 + w116*w97 + w90*w99) - y_8*w20 - y_9*w22 - w111
    w118 = y_5*w26
    out[8] = y_7*w20 + y_4*w118 + y_4*(y_4*(y_2*w19 + w15*w19) + w118) + y_6*w27 + yp_3*w24 + w29*w33
    out[9] = y_7*w22 + y_4*w25 + y_4*w28 + y_6*w21 + yp_3*w30 + w24*w33
    w120 = (1.0/p_42)
    w119 = -y_10
    w122 = -y_11 - w119
    w123 = _Ramp(u_0, p_55) - _Ramp(u_0 - 1.0, p_55)
    w127 = math.sqrt(2.0)
    w124 = (1.0/p_43)
    w128 = math.sqrt(w124)
    w129 = p_53*p_54*w127*w128
    w132 = 2.0*w129
    w130 = p_56*w129
    w131 = w123*w130
    w125 = 2.0*w124*(p_56*p_56)*(p_53*p_53)*(p_54*p_54)
    w126 = w125*(w123*w123)
    w121 = (p_45*p_45)
    w133 = w122*w123*w132/(w131 + math.sqrt(w126 + 4.0*math.sqrt(w121 + (w122*w122))))
    w134 = -y_12 - w119
    w135 = _Ramp(-u_0, p_55) - _Ramp(-u_0 - 1.0, p_55)
    w138 = w132*w135
    w137 = w130*w135
    w136 = w125*(w135*w135)
    w139 = w134*w138/(w137 + math.sqrt(w136 + 4.0*math.sqrt(w121 + (w134*w134))))
    out[10] = -p_49 + p_47*yp_10*w120 + p_51*_Ramp(-p_50 - p_44 - w119, p_52) + w133 + w139
    w143 = w106*w107
    w142 = p_57 - p_44
    w144 = p_48 + p_35
    w145 = -p_44 + y_11
    w140 = -y_12
    w141 = p_38*(y_11 + w140)
    out[11] = y_5*w143 - p_58*_Ramp(-y_11 - w142, p_52) + yp_11*w120*(w103*w143 + w144) - w133 + w138*w145/(w137 + math.sqrt(w136 + 4.0*math.sqrt(w121 + (w145*w145)))) + w141
    w146 = -p_44 - w140
    out[12] = -y_5*w108 - p_58*_Ramp(-y_12 - w142, p_52) + 2.0*p_53*p_54*w123*w127*w128*w146/(w131 + math.sqrt(w126 + 4.0*math.sqrt(w121 + (w146*w146)))) + yp_12*w120*(-w108*w109 + w144) - w139 - w141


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
    w0 = p_14 - p_1
    w1 = math.cos(y_0)
    w2 = p_16 - p_3
    w3 = math.sin(y_0)
    out[0] = p_1 + w0*w1 + w2*w3
    out[1] = p_15
    w4 = p_3 - w0*w3 + w1*w2
    out[2] = w4
    w5 = math.atan2(0.0, w1)
    out[3] = w5
    out[4] = math.asin(w3)
    out[5] = w5
    w9 = -p_6
    w10 = p_23 + w9
    w11 = math.sin(y_1)
    w6 = -p_4
    w7 = p_21 + w6
    w8 = math.cos(y_1)
    out[6] = p_4 + w10*w11 + w7*w8
    out[7] = p_22
    w12 = p_6 + w10*w8 - w11*w7
    out[8] = w12
    w13 = math.atan2(0.0, w8)
    out[9] = w13
    out[10] = math.asin(w11)
    out[11] = w13
    w14 = -p_4 + p_7
    w15 = (w14*w14)
    w16 = -p_5 + p_8
    w17 = (w16*w16)
    w18 = -p_6 + p_9
    w19 = (w18*w18)
    w20 = w15 + w17 + w19
    w21 = math.sqrt(w20)
    w22 = (1.0/w21)
    w23 = w11*w22
    w24 = p_28 + w6
    w25 = (1.0/w20)
    w26 = w18*w25
    w27 = w14*w26
    w28 = w15*w25
    w29 = w17*w25
    w30 = w28 + w29
    w31 = (1.0/math.sqrt(w30))
    w32 = w28*w31 + w29*w31
    w33 = w31*w32
    w34 = -w27*w33 + w27
    w35 = w11*w34
    w36 = (1.0/w30)
    w37 = w15*w36
    w38 = w19/(w20*w20)
    w39 = w28 + w29*w36 + w37*w38
    w40 = w35 + w39*w8
    w41 = p_29 - p_5
    w42 = w16*w26
    w43 = -w33*w42 + w42
    w44 = w14*w16
    w45 = w25*w44
    w46 = w36*w38
    w47 = -w36*w45 + w44*w46 + w45
    w48 = p_30 + w9
    w49 = w19*w25 + (w32*w32)
    w50 = w34*w8
    out[12] = y_2*(w14*w22*w8 + w18*w23) + p_4 + w24*w40 + w41*(w11*w43 + w47*w8) + w48*(w11*w49 + w50)
    w54 = w16*w22
    w51 = w28*w36
    w52 = w17*w46
    w53 = w29 + w51 + w52
    out[13] = y_2*w54 + p_5 + w24*w47 + w41*w53 + w43*w48
    w55 = -w11*w39 + w50
    w56 = -w11*w47 + w43*w8
    w57 = -w35 + w49*w8
    w58 = y_2*(-w14*w23 + w18*w22*w8) + p_6 + w24*w55 + w41*w56 + w48*w57
    out[14] = w58
    out[15] = math.atan2(w47, w40)
    out[16] = -math.asin(w55)
    out[17] = math.atan2(w56, w57)
    w59 = y_2 + w21
    out[18] = w59
    w60 = -p_31 + w59
    w61 = -p_32 + w60
    w62 = y_5*p_40
    w63 = -w60
    out[19] = -_Ramp(p_39*_Ramp(w61, p_41) + w62*_Fade(w61, p_41), 1.0) + _Ramp(p_39*_Ramp(w63, p_41) - w62*_Fade(w63, p_41), 1.0)
    out[20] = p_49
    out[21] = y_10
    w64 = -y_10
    w65 = p_44 + w64
    out[22] = p_51*_Ramp(-p_50 - w65, p_52)
    w66 = math.sqrt(2.0)
    w67 = (1.0/p_43)
    w68 = math.sqrt(w67)
    w70 = -y_11 - w64
    w71 = _Ramp(u_0, p_55) - _Ramp(u_0 - 1.0, p_55)
    w74 = p_53*p_54*w66*w68
    w75 = p_56*w74
    w76 = w71*w75
    w72 = 2.0*w67*(p_56*p_56)*(p_53*p_53)*(p_54*p_54)
    w73 = w72*(w71*w71)
    w69 = (p_45*p_45)
    w77 = -p_44 + y_11
    w78 = _Ramp(-u_0, p_55) - _Ramp(-u_0 - 1.0, p_55)
    w81 = 2.0*w74
    w80 = w75*w78
    w79 = w72*(w78*w78)
    out[23] = 2.0*p_53*p_54*w66*w68*w70*w71/(w76 + math.sqrt(w73 + 4.0*math.sqrt(w69 + (w70*w70)))) - w77*w78*w81/(w80 + math.sqrt(w79 + 4.0*math.sqrt(w69 + (w77*w77))))
    w82 = -y_12 - w64
    w83 = -p_44 + y_12
    out[24] = 2.0*p_53*p_54*w66*w68*w78*w82/(w80 + math.sqrt(w79 + 4.0*math.sqrt(w69 + (w82*w82)))) - w71*w81*w83/(w76 + math.sqrt(w73 + 4.0*math.sqrt(w69 + (w83*w83))))
    w84 = p_57 - p_44
    out[25] = p_58*_Ramp(-y_11 - w84, p_52)
    out[26] = p_58*_Ramp(-y_12 - w84, p_52)
    out[27] = -p_49*w65
    out[28] = y_11
    out[29] = y_12
    w85 = (y_5*y_5)
    w86 = (p_33*p_33)
    w87 = 3.141592653589793/4.0
    w88 = w87*(-(p_34*p_34) + w86)
    out[30] = -y_5*p_36*(1.0/math.sqrt((p_46*p_46) + w85)) - y_5*p_37 + 3.141592653589793*y_11*w86/4.0 - y_12*w88
    out[31] = y_0
    w89 = (y_4*y_4)
    w92 = y_4*w24
    w93 = -y_4*w47*w48 + w43*w92
    w98 = w54*w93
    w90 = 0.0
    w96 = w14*w22
    w91 = 0.0
    w97 = w18*w22
    w94 = y_4*w41*w47 - w53*w92
    w95 = -y_4*w41*w43 + y_4*w48*w53
    w99 = y_2*y_4
    w100 = w18*w99/w20**(3.0/2.0)
    w101 = w100*w17*w36
    w102 = y_5*w96 + w100*w37 + w101
    w103 = w96*w99
    w104 = y_5*w18*w22 - w103*w33
    w105 = w89*(y_2*y_2)
    w106 = w103*w31
    w107 = w31*w95
    w108 = w31*w93
    w109 = (y_3*y_3)
    w110 = (1.0/p_42)
    w111 = y_10*w110
    w113 = p_48 + p_35
    w114 = y_12*w110
    w112 = y_11*w110
    out[32] = y_4*(y_4*p_25*(w47*w47) + y_4*p_26*(w53*w53) + y_4*p_27*(w43*w43))/2.0 + p_19*w89/2.0 + p_17*p_0*w12 + p_17*(w89*(w10*w10) + w89*(w7*w7))/2.0 + p_24*p_0*w58 + p_24*(y_5*w98 + y_5*(w90*w96 + w91*w97) + y_5*(w94*w97 + w95*w96 + w98) + w101*w90 + w102*w90 + w102*w95 + w104*w91 + w104*w94 + w105*w51 + w105*w52 - w106*(-w27*w31*w90 + w32*w91) - w106*(-w107*w27 - w108*w42 + w32*w94) - w31*w42*w99*(-w107*w54 + w108*w96) + w85 + (w90*w90) + w90*(w34*w94 + w39*w95 + w47*w93) + (w91*w91) + w91*(w34*w95 + w43*w93 + w49*w94) + (w93*w93) + w93*(w43*w91 + w47*w90) + (w94*w94) + w94*(w34*w90 + w49*w91) + (w95*w95) + w95*(w34*w91 + w39*w90))/2.0 + p_12*w109/2.0 + p_10*p_0*w4 + p_10*(w109*(w0*w0) + w109*(w2*w2))/2.0 + p_47*p_42*(-w111 + math.exp(w111) - 1.0) + p_39*_RampIntegral(w61, p_41) + p_39*_RampIntegral(w63, p_41) + p_42*(w113 - w61*w88)*(-w114 + math.exp(w114) - 1.0) + p_42*(w113 + w60*w86*w87)*(-w112 + math.exp(w112) - 1.0)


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
    c27 = p_10*w31
    c28 = -y_8
    c29 = -y_9
    w32 = p_16 + w0
    out[65] = -c27*p_0*d_w2__0 + c28*d_w24__0 + c29*d_w30__0 - p_10*p_0*w32*d_w5__0
    w35 = -w31
    d_w33__3 = 2.0*y_3
    d_w34__3 = w32*d_w33__3
    out[68] = (p_12 + p_10*((w32*w32) + (w35*w35)))*c - (p_10*w35 + c27)*d_w34__3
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
    c34 = p_17*w39
    c35 = p_24*p_0
    w51 = w44*w47
    w52 = w11*w47
    w53 = w48*w52
    w54 = w45 + w51 + w53
    w68 = p_29 - p_5
    w71 = w59*w68
    w114 = -w54*w62 + w71
    w91 = w12*w41*w7
    w92 = -w58*w91 + w91
    w67 = w54*w60
    w69 = -w50*w68 + w67
    w94 = w13*w41
    w95 = (w57*w57) + w94
    c36 = c35*w56
    w65 = w16*w7
    w66 = y_2*w65
    w37 = p_23 + w36
    w98 = w44 + w45*w47 + w49*w9
    c3 = (w56*w56)
    w72 = y_2*w12/w14**(3.0/2.0)
    w73 = w52*w72
    c39 = p_24*w64
    out[79] = -(-p_24*p_0*w59*w64 + c34*p_0 + c35*w114*w92 + c35*w69*w95 + c36*w57*w66)*d_w18__1 + c29*d_w21__1 + c28*d_w27__1 - (p_17*p_0*w37 - p_24*p_0*w114*w98 - p_24*p_0*w69*w92 + c3*c35*w66*w91 + c35*w73 + c39*p_0*w50)*d_w8__1
    w74 = w47*w72*w9 + w54*w62 - w71 + w73
    c31 = p_24*w74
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
    w116 = w12*w16
    w112 = -w68
    w115 = -w60
    w113 = -w62
    k5 = -w116*(w112*w50 - w115*w54 - w69) - w65*(-w112*w59 + w113*w54 - w114) - w99*(-w113*w50 + w115*w59 + w64)
    w106 = (p_33*p_33)
    w107 = 3.141592653589793/4.0
    w108 = w107*(-(p_34*p_34) + w106)
    w103 = y_2 - p_31 + w15
    w104 = -w103
    w105 = y_5*p_40
    w109 = -p_32 + w103
    w110 = (1.0/math.sqrt((y_2*y_2) + 2.0*y_2*w15 + w14))*(-y_5*p_36*(1.0/math.sqrt((y_5*y_5) + (p_46*p_46))) - y_5*p_37 + 3.141592653589793*y_11*w106/4.0 - y_12*w108 + _Ramp(p_39*_Ramp(w104, p_41) - w105*_Fade(w104, p_41), 1.0) - _Ramp(p_39*_Ramp(w109, p_41) + w105*_Fade(w109, p_41), 1.0))
    c9 = (y_5*y_5)
    c10 = c9 + (p_46*p_46)
    c11 = p_36*(1.0/math.sqrt(c10))
    c12 = _Fade(w109, p_41)
    c13 = c12*w105 + p_39*_Ramp(w109, p_41)
    c7 = _Fade(w104, p_41)
    c8 = -c7*w105 + p_39*_Ramp(w104, p_41)
    c6 = (y_2*y_2) + 2.0*y_2*w15 + w14
    c14 = (-y_5*c11 - y_5*p_37 + 3.141592653589793*y_11*w106/4.0 - y_12*w108 - _Ramp(c13, 1.0) + _Ramp(c8, 1.0))/c6**(3.0/2.0)
    c15 = (1.0/math.sqrt(c6))
    c16 = c15*_Ramp_dx(c8, 1.0)
    d_w104__2 = -1.0
    c17 = c15*_Ramp_dx(c13, 1.0)
    d_w110__2 = -(y_2*c14 + c14*w15) + (c16*p_39*_Ramp_dx(w104, p_41) - c16*w105*_Fade_dx(w104, p_41))*d_w104__2 - (c17*p_39*_Ramp_dx(w109, p_41) + c17*w105*_Fade_dx(w109, p_41))
    d_w111__2 = w110 + c0*d_w110__2
    d_w66__2 = w65
    d_w70__2 = -w58*d_w66__2
    d_w73__2 = w52*d_w72__2
    d_w74__2 = w47*w9*d_w72__2 + d_w73__2
    d_w117__2 = w116*d_w70__2 + w65*d_w74__2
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
    c37 = p_24*w70
    c38 = 2.0*y_6
    w85 = y_4*w50*w68 - y_4*w67
    w80 = y_4*w59
    w87 = w56*(w43*w56*w81 - w55*w86)
    w89 = w56*w88
    w100 = y_4*w54*w85 + y_4*w77*w98 + w16*w7*w82 - w80*w93 - w87*w99 - w89*w91 - w92*w96
    d_w83__2 = w16*d_w82__2
    d_w90__2 = w10*d_w83__2 + w65*d_w87__2 - w55*d_w89__2
    d_w97__2 = w12*d_w83__2 + w57*d_w88__2
    out[80] = c31*d_w100__2 + k5*d_w111__2 + y_7*p_24*d_w117__2 + c29*d_w21__2 + c28*d_w27__2 - c36*(w18*w57 + w56*w8*w91)*d_w66__2 + (p_24*w97 + c37*c38)*d_w70__2 - c35*w8*d_w73__2 + (p_24*w100 + c31*c38)*d_w74__2 + c39*d_w90__2 + c37*d_w97__2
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
    c32 = p_25*w54
    d_w101__4 = w50*d_w75__4
    c33 = p_27*w54
    d_w102__4 = w59*d_w101__4
    d_w76__4 = w37*d_w75__4
    d_w78__4 = w50
    d_w79__4 = w54*w62 - w71
    d_w83__4 = w16*d_w82__4
    d_w90__4 = w78*d_w77__4 + (w77 - w85)*d_w78__4 + w80*d_w79__4 + (w79 - w84)*d_w80__4 + w10*d_w83__4 - w78*d_w85__4 + w65*d_w87__4 - w55*d_w89__4
    d_w97__4 = -(w54*w79 - w77*w92) + y_4*w92*d_w77__4 + w93*d_w78__4 - c5*d_w79__4 + w12*d_w83__4 + w57*d_w88__4 + w78*d_w93__4 - w95*d_w96__4
    out[82] = c31*d_w100__4 - c32*w59*d_w101__4 + (c32 - c33)*d_w102__4 + c33*w50*w59*d_w75__4 - (p_17*w40 + c34)*d_w76__4 + c39*d_w90__4 + c37*d_w97__4
    d_w86__5 = c2*w56
    d_w87__5 = k2*d_w86__5
    d_w88__5 = -w65*d_w86__5
    d_w89__5 = w56*d_w88__5
    d_w100__5 = -w99*d_w87__5 - w91*d_w89__5
    d_w105__5 = p_40
    d_w110__5 = -(c11*c15 + c15*p_37 - c15*c9*p_36/c10**(3.0/2.0)) - (c12*c17 + c16*c7)*d_w105__5
    d_w111__5 = c0*d_w110__5
    d_w90__5 = w65*d_w87__5 - w55*d_w89__5
    d_w97__5 = w57*d_w88__5
    out[83] = c31*d_w100__5 + k5*d_w111__5 + c39*d_w90__5 + c37*d_w97__5
    out[84] = p_19 + p_17*((w37*w37) + (w40*w40)) + p_25*(w50*w50) + p_26*(w54*w54) + p_27*(w59*w59) + p_24*((w64*w64) + (w70*w70) + (w74*w74))
    w117 = w116*w70 + w64*w99 + w65*w74
    c30 = p_24*w117
    out[85] = c30
    out[86] = -w27
    out[87] = -w21
    d_w110__11 = 3.141592653589793*c15*w106/4.0
    d_w111__11 = c0*d_w110__11
    out[89] = k5*d_w111__11
    d_w110__12 = -c15*w108
    d_w111__12 = c0*d_w110__12
    out[90] = k5*d_w111__12
    out[92] = (c28 + c35)*d_w20__1 + c29*d_w22__1
    k6 = p_24*w65
    k7 = p_24*w99
    k8 = p_24*w116
    out[93] = k6*d_w100__2 - d_w111__2 + y_6*p_24*d_w117__2 + k7*d_w90__2 + k8*d_w97__2
    out[95] = k6*d_w100__4 + k7*d_w90__4 + k8*d_w97__4
    out[96] = k6*d_w100__5 - d_w111__5 + k7*d_w90__5 + k8*d_w97__5
    out[97] = c30
    out[98] = p_24*(w46 + w94)
    out[99] = -w20
    out[100] = -w22
    out[102] = -d_w111__11
    out[103] = -d_w111__12
    w33 = (y_3*y_3)
    out[104] = yp_3*d_w24__0 + w33*d_w29__0
    d_w118__1 = y_5*d_w26__1
    c40 = (y_4*y_4)
    out[105] = c2*d_w118__1 + (y_2*c40 + c40*w15)*d_w19__1 + y_7*d_w20__1 + y_6*d_w27__1
    out[106] = c40*w19 + y_6*d_w27__2
    out[107] = w24*c + w29*d_w33__3
    w118 = y_5*w26
    out[108] = c2*(y_2*w19 + w15*w19) + 2.0*w118
    d_w118__5 = w26
    out[109] = c2*d_w118__5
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
    w120 = (1.0/p_42)
    w119 = -y_10
    d_w119__10 = -1.0
    w122 = -y_11 - w119
    c18 = (w122*w122)
    w123 = _Ramp(u_0, p_55) - _Ramp(u_0 - 1.0, p_55)
    w127 = math.sqrt(2.0)
    w124 = (1.0/p_43)
    w128 = math.sqrt(w124)
    w129 = p_53*p_54*w127*w128
    w132 = 2.0*w129
    w121 = (p_45*p_45)
    c19 = math.sqrt(c18 + w121)
    w125 = 2.0*w124*(p_56*p_56)*(p_53*p_53)*(p_54*p_54)
    w126 = w125*(w123*w123)
    c20 = math.sqrt(4.0*c19 + w126)
    w130 = p_56*w129
    w131 = w123*w130
    c21 = c20 + w131
    k3 = -2.0*c18*w123*w132/(c19*c20*(c21*c21)) + w123*w132/c21
    d_w122__10 = -d_w119__10
    d_w133__10 = k3*d_w122__10
    w134 = -y_12 - w119
    c22 = (w134*w134)
    w135 = _Ramp(-u_0, p_55) - _Ramp(-u_0 - 1.0, p_55)
    w138 = w132*w135
    c26 = 2.0*w138
    c23 = math.sqrt(c22 + w121)
    w136 = w125*(w135*w135)
    c24 = math.sqrt(4.0*c23 + w136)
    w137 = w130*w135
    c25 = c24 + w137
    k4 = -c22*c26/(c23*c24*(c25*c25)) + w138/c25
    d_w134__10 = -d_w119__10
    d_w139__10 = k4*d_w134__10
    out[140] = p_47*w120*c - p_51*_Ramp_dx(-p_50 - p_44 - w119, p_52)*d_w119__10 + d_w133__10 + d_w139__10
    d_w122__11 = -1.0
    d_w133__11 = k3*d_w122__11
    out[141] = d_w133__11
    d_w134__12 = -1.0
    d_w139__12 = k4*d_w134__12
    out[142] = d_w139__12
    w143 = w106*w107
    out[145] = yp_11*w120*w143
    out[148] = w143
    out[153] = -d_w133__10
    w142 = p_57 - p_44
    w144 = p_48 + p_35
    d_w141__11 = p_38
    w145 = -p_44 + y_11
    c41 = (w145*w145)
    c42 = math.sqrt(c41 + w121)
    c43 = math.sqrt(4.0*c42 + w136)
    c44 = c43 + w137
    out[154] = p_58*_Ramp_dx(-y_11 - w142, p_52) + w120*(w103*w143 + w144)*c - d_w133__11 + d_w141__11 - (c26*c41/(c42*c43*(c44*c44)) - w138/c44)
    d_w140__12 = -1.0
    d_w141__12 = p_38*d_w140__12
    out[155] = d_w141__12
    out[158] = -yp_12*w108*w120
    out[161] = -w108
    out[166] = -d_w139__10
    out[167] = -d_w141__11
    w140 = -y_12
    w146 = -p_44 - w140
    c45 = (w146*w146)
    c46 = math.sqrt(c45 + w121)
    c47 = math.sqrt(4.0*c46 + w126)
    c48 = c47 + w131
    d_w146__12 = -d_w140__12
    out[168] = p_58*_Ramp_dx(-y_12 - w142, p_52) + w120*(-w108*w109 + w144)*c - d_w139__12 - d_w141__12 - (4.0*c45*p_53*p_54*w123*w127*w128/(c46*c47*(c48*c48)) - 2.0*p_53*p_54*w123*w127*w128/c48)*d_w146__12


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


@nb.njit(cache=True)
def _cache_probe(x):
    return x


def cached():
    """Whether numba's cache holds the compiled functions of this file (compiles a
    trivial function to find out: its cache entry is written with the others)."""
    if not _cache_probe.signatures:
        _cache_probe.compile((nb.float64,))
        _cache_probe.disable_compile()
    return bool(_cache_probe.stats.cache_hits)


STATE_NAMES = ('theta', 'P1_swing', 'P1_stroke', 'theta_dot', 'P1_swing_dot', 'P1_stroke_dot', 'P1_swing_dot_acc', 'P1_stroke_dot_acc', 'lambda_P1_x', 'lambda_P1_y', 'p_boom_pump', 'p_boom_A', 'p_boom_B')
PARAMETER_NAMES = ('gravity', 'points.pivot.x', 'points.pivot.y', 'points.pivot.z', 'points.P1_barrel.x', 'points.P1_barrel.y', 'points.P1_barrel.z', 'points.P1_rod.x', 'points.P1_rod.y', 'points.P1_rod.z', 'bodies.V2.mass', 'bodies.V2.inertia.xx', 'bodies.V2.inertia.yy', 'bodies.V2.inertia.zz', 'bodies.V2.cm.x', 'bodies.V2.cm.y', 'bodies.V2.cm.z', 'bodies.P1A.mass', 'bodies.P1A.inertia.xx', 'bodies.P1A.inertia.yy', 'bodies.P1A.inertia.zz', 'bodies.P1A.cm.x', 'bodies.P1A.cm.y', 'bodies.P1A.cm.z', 'bodies.P1B.mass', 'bodies.P1B.inertia.xx', 'bodies.P1B.inertia.yy', 'bodies.P1B.inertia.zz', 'bodies.P1B.cm.x', 'bodies.P1B.cm.y', 'bodies.P1B.cm.z', 'cylinders.P1.closed_length', 'cylinders.P1.stroke', 'cylinders.P1.bore', 'cylinders.P1.rod_diameter', 'cylinders.P1.dead_volume', 'cylinders.P1.friction', 'cylinders.P1.viscous', 'cylinders.P1.leakage', 'cylinders.stop_stiffness', 'cylinders.stop_damping', 'cylinders.stop_width', 'fluid.bulk_modulus', 'fluid.density', 'circuit.tank_pressure', 'circuit.pressure_floor', 'cylinders.friction_speed', 'circuit.boom.pump_volume', 'circuit.boom.line_volume', 'circuit.boom.pump_flow', 'circuit.boom.relief_pressure', 'circuit.boom.relief_gain', 'circuit.boom.relief_width', 'circuit.boom.valve_area', 'circuit.boom.valve_discharge', 'circuit.boom.valve_width', 'circuit.boom.pipe_resistance', 'circuit.boom.makeup_cracking', 'circuit.boom.makeup_gain')
INPUT_NAMES = ('valve_boom',)
OUTPUT_NAMES = ('V2.x', 'V2.y', 'V2.z', 'V2.yaw', 'V2.pitch', 'V2.roll', 'P1A.x', 'P1A.y', 'P1A.z', 'P1A.yaw', 'P1A.pitch', 'P1A.roll', 'P1B.x', 'P1B.y', 'P1B.z', 'P1B.yaw', 'P1B.pitch', 'P1B.roll', 'cyl_P1', 'stop_P1', 'Q_boom_pump', 'p_boom_pump', 'Q_boom_relief', 'Q_boom_A', 'Q_boom_B', 'Q_boom_makeup_A', 'Q_boom_makeup_B', 'P_pumps', 'p_P1_A', 'p_P1_B', 'F_P1', 'theta', 'E')
