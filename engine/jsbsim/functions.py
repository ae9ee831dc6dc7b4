"""JSBSim's function language, compiled once into numpy closures evaluated for N points at a time.

Beyond the region aeset can call attainable (alpha, beta past X; a surface past its limit) a
table may continue with its end slope (``Table.ext``) instead of holding its end value: values
there are never attainable, and the slope keeps Newton's Jacobian regular while an iterate is
out there on its way back.  Inside X and U every table is exactly JSBSim's.

Semantics follow JSBSim-Team/jsbsim, src/math/FGFunction.cpp and src/math/FGTable.cpp: tables
interpolate linearly in each argument and clamp at the end breakpoints (never extrapolate);
``quotient`` by zero gives +inf; ``sign(0)`` is +1; comparisons give 1 or 0; ``ifthen`` and
``switch`` pick per point.  ``random``, ``urandom`` and the rotation_* operations are refused.

A compiled expression is a callable ``f(env) -> ndarray (N,)``; ``env.get(name)`` returns a
property's values for the batch (``Env`` below caches each property once per batch).
``refs`` of a compiled expression lists every property it reads, with the element that read it,
so a model can be checked for unknown inputs when it is loaded.
"""
from __future__ import annotations

import contextvars
import math

import numpy as np

from .lookup import Bank, Table  # Table is read by propeller.py, piston.py too
from .xml import JSBSimError, Node


class Env:
    """Property values for one batch of N points: fixed inputs plus lazily computed properties."""

    def __init__(self, n: int, values: dict, providers: dict):
        self.n = n
        self.values = values
        self.providers = providers
        self._busy: set = set()
        self.located: dict = {}   # the tables' cells of each key array (lookup.Breaks.locate)
        self.banks: dict = {}     # each table bank's values and cells (lookup.Bank.read)

    def get(self, name: str) -> np.ndarray:
        """A property's values: arrays (N,) or scalars (constant over the batch)."""
        v = self.values.get(name)
        if v is None:
            name = name.lstrip("/")
            if name in self._busy:
                raise JSBSimError(f"property {name} depends on itself")
            self._busy.add(name)
            v = self.providers[name](self)
            self._busy.discard(name)
            self.values[name] = v
        elif callable(v):   # a lazily derived state input
            v = self.values[name] = v()
        return v


class Expr:
    """A compiled expression: ``fn(env)`` and the properties it reads, ``refs`` [(name, node)]."""

    __slots__ = ("fn", "refs", "const", "table", "args", "subs")

    def __init__(self, fn, refs, const=None):
        self.fn = fn
        self.refs = refs
        self.const = const
        self.table = None
        self.args = ()
        self.subs = ()

    def __call__(self, env):
        return self.fn(env)


def constant(v: float) -> Expr:
    return Expr(lambda env: v, [], v)


def property_ref(text: str, node: Node) -> Expr:
    """``name`` or ``-name`` (JSBSim's FGPropertyValue sign), or a plain number (FGParameterValue)."""
    s = text.strip()
    try:
        return constant(float(s))
    except ValueError:
        pass
    if not s:
        raise node.fail("empty property name")
    if s.endswith("[0]"):   # "x[0]" is "x"
        s = s[:-3]
    if s.startswith("-"):
        name = s[1:]
        return Expr(lambda env: -env.get(name), [(name, node)])
    return Expr(lambda env: env.get(s), [(s, node)])


# -- tables ----------------------------------------------------------------------------
# how the tables of the model being compiled are read (``tables.INTERPOLATIONS``); ``load_jsbsim``
# sets it around one model's compilation, so a model's tables all read alike
TABLE_INTERPOLATION: contextvars.ContextVar[str] = contextvars.ContextVar("table_interpolation", default="linear")
# the table expressions compiled while a model is built (``JSBSimModel``), for ``bank_tables``
COMPILED_TABLES: contextvars.ContextVar[list | None] = contextvars.ContextVar("compiled_tables", default=None)


def _numbers(node: Node, text: str) -> list[float]:
    try:
        return [float(x) for x in text.split()]
    except ValueError:
        raise node.fail("table data are not all numbers") from None


def _table2d(node: Node) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    lines = [ln for ln in node.text.strip().splitlines() if ln.split()]
    cols = np.array(_numbers(node, lines[0]))
    rows, data = [], []
    for ln in lines[1:]:
        v = _numbers(node, ln)
        if len(v) != cols.size + 1:
            raise node.fail(f"a row has {len(v) - 1} values for {cols.size} columns")
        rows.append(v[0])
        data.append(v[1:])
    return np.array(rows), cols, np.array(data)


def compile_table(node: Node) -> Expr:
    ivars = node.all("independentVar")
    if not ivars:
        raise node.fail("table without <independentVar>")
    order = {"row": 0, "column": 1, "table": 2}
    args = [None, None, None]
    for iv in ivars:
        k = order.get(iv.attrs.get("lookup", "row"))
        if k is None:
            raise iv.fail(f"lookup {iv.attrs.get('lookup')!r} is not supported (row, column, table)")
        args[k] = property_ref(iv.text, iv)
    args = [a for a in args if a is not None]
    if len(args) != len(ivars):
        raise node.fail("two independentVar elements have the same lookup")
    datas = node.all("tableData")
    if not datas:
        raise node.fail("table without <tableData>")
    if len(args) == 1:
        v = np.array(_numbers(datas[0], datas[0].text))
        if v.size < 2 or v.size % 2:
            raise datas[0].fail("a 1-D table needs pairs of key and value")
        bp, data = [v[0::2]], v[1::2]
    elif len(args) == 2:
        r, c, d = _table2d(datas[0])
        bp, data = [r, c], d
    else:
        keys, planes = [], []
        for td in datas:
            if "breakPoint" not in td.attrs:
                raise td.fail("a 3-D table's tableData needs breakPoint")
            keys.append(float(td.attrs["breakPoint"]))
            r, c, d = _table2d(td)
            if planes and (d.shape != planes[0][2].shape or np.any(r != planes[0][0]) or np.any(c != planes[0][1])):
                raise td.fail("the planes of a 3-D table have different breakpoints")
            planes.append((r, c, d))
        bp = [np.array(keys), planes[0][0], planes[0][1]]
        data = np.stack([p[2] for p in planes])
        args = [args[2], args[0], args[1]]
    for b in bp:
        if np.any(np.diff(b) < 0):
            raise node.fail("breakpoints are not increasing")
    table = Table(bp, data, TABLE_INTERPOLATION.get())
    fns = [a.fn for a in args]
    if len(fns) == 1:
        f0 = fns[0]
        fn = lambda env: table(f0(env), env=env)  # noqa: E731
    else:
        fn = lambda env: table(*(f(env) for f in fns), env=env)  # noqa: E731
    e = Expr(fn, [ref for a in args for ref in a.refs])
    e.table = table  # the X region reads the breakpoints
    e.args = args
    compiled = COMPILED_TABLES.get()
    if compiled is not None:
        compiled.append(e)
    return e


def _key_of(arg: Expr):
    """A table argument that is one property (name, negated), else None."""
    if len(arg.refs) != 1 or arg.subs or arg.table is not None or arg.const is not None:
        return None
    name, node = arg.refs[0]
    return name.strip().lstrip("/"), node.text.strip().startswith("-")


def bank_tables(exprs: list[Expr]) -> list[Bank]:
    """Group the table expressions that read the same properties through the same breakpoints
    into banks (``lookup.Bank``): each such table then reads its row of its bank's values,
    computed once per ``Env``.  Values are unchanged: a bank interpolates each table as it alone
    would, and the end-slope continuation (``Table.ext``) is still each table's own."""
    groups: dict = {}
    for e in exprs:
        keys = tuple(_key_of(a) for a in e.args)
        if None in keys or e.table.smooth is not None:
            continue
        groups.setdefault((keys, tuple(id(b) for b in e.table.breaks), e.table.data.shape), []).append(e)
    banks = []
    for members in groups.values():
        if len(members) >= 2:
            banks.append(Bank([e.table for e in members]))
    return banks


# -- operations --------------------------------------------------------------------------
def _fold(op):
    def make(args):
        fns = [a.fn for a in args]
        first, rest = fns[0], fns[1:]
        if len(rest) == 1:
            second = rest[0]
            return lambda env: op(first(env), second(env))

        def fn(env):
            v = first(env)
            for f in rest:
                v = op(v, f(env))
            return v
        return fn
    return make


def _product(args):
    """JSBSim's product, left to right; a factor that is exactly 0 for the whole batch (a retracted
    speedbrake's position, a constant 0) gives 0 without evaluating the tables it multiplies
    (every table value is finite): the f16's four speedbrake terms were a quarter of its loads."""
    fns = [a.fn for a in args]
    cheap = [k for k, a in enumerate(args) if a.table is None]
    if len(cheap) == len(args):
        return _fold(np.multiply)(args)

    def fn(env):
        vals = [None] * len(fns)
        for k in cheap:
            v = vals[k] = fns[k](env)
            if (v.ndim == 0 and v == 0.0) if type(v) is np.ndarray else v == 0.0:   # a scalar 0
                return np.zeros(env.n)
        v = vals[0] if vals[0] is not None else fns[0](env)
        for k in range(1, len(fns)):
            v = v * (vals[k] if vals[k] is not None else fns[k](env))
        return v
    return fn


def _unary(f):
    def make(args):
        a = args[0].fn
        return lambda env: f(a(env))
    return make


def _binary(f):
    def make(args):
        a, b = args[0].fn, args[1].fn
        return lambda env: f(a(env), b(env))
    return make


def _quotient(a, b):
    b = np.asarray(b, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(b != 0.0, np.asarray(a, dtype=float) / np.where(b != 0.0, b, 1.0), np.inf)


def _log(f):
    def g(x):
        x = np.asarray(x, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(x > 0, f(np.where(x > 0, x, 1.0)), -np.inf)
    return g


def _truthy(x):
    return np.abs(np.asarray(x, dtype=float)) > 1e-9   # FGFunction::GetBinary


def _ifthen(args):
    return lambda env: np.where(_truthy(args[0](env)), args[1](env), args[2](env))


def _switch(args):
    def fn(env):
        i = np.floor(np.asarray(args[0](env), dtype=float) + 0.5)
        out = np.full(env.n, np.nan)   # an index beyond the values: JSBSim throws
        for k, a in enumerate(args[1:]):
            out = np.where(i == k, a(env), out)
        return out
    return fn


def _interpolate1d(args):
    def fn(env):
        x = np.asarray(args[0](env), dtype=float)
        ks = [args[j](env) for j in range(1, len(args), 2)]
        vs = [args[j](env) for j in range(2, len(args), 2)]
        out = np.where(x <= ks[0], vs[0], vs[-1])
        for k in range(len(ks) - 2, -1, -1):
            with np.errstate(divide="ignore", invalid="ignore"):
                mid = vs[k] + (x - ks[k]) / (ks[k + 1] - ks[k]) * (vs[k + 1] - vs[k])
            out = np.where((x > ks[0]) & (x < ks[k + 1]) & (x >= ks[k]), mid, out)
        return out
    return fn


OPS = {
    "sum": (_fold(np.add), 1), "difference": (_fold(np.subtract), 1), "product": (_product, 1),
    "quotient": (_binary(_quotient), 2), "pow": (_binary(np.power), 2), "atan2": (_binary(np.arctan2), 2),
    "sqrt": (_unary(np.sqrt), 1), "exp": (_unary(np.exp), 1), "abs": (_unary(np.abs), 1),
    "sin": (_unary(np.sin), 1), "cos": (_unary(np.cos), 1), "tan": (_unary(np.tan), 1),
    "asin": (_unary(np.arcsin), 1), "acos": (_unary(np.arccos), 1), "atan": (_unary(np.arctan), 1),
    "ln": (_unary(_log(np.log)), 1), "log10": (_unary(_log(np.log10)), 1), "log2": (_unary(_log(np.log2)), 1),
    "toradians": (_unary(lambda x: x * (math.pi / 180.0)), 1),
    "todegrees": (_unary(lambda x: x * (180.0 / math.pi)), 1),
    "sign": (_unary(lambda x: np.where(np.asarray(x) < 0, -1.0, 1.0)), 1),
    "integer": (_unary(np.trunc), 1), "fraction": (_unary(lambda x: x - np.trunc(x)), 1),
    "floor": (_unary(np.floor), 1), "ceil": (_unary(np.ceil), 1),
    "min": (_fold(np.minimum), 1), "max": (_fold(np.maximum), 1),
    "avg": (lambda args: (lambda env: sum(a(env) for a in args) / len(args)), 1),
    "mod": (_binary(lambda a, b: np.fmod(np.trunc(a), np.trunc(b))), 2),
    "fmod": (_binary(np.fmod), 2),
    "lt": (_binary(lambda a, b: (np.asarray(a) < b) * 1.0), 2), "le": (_binary(lambda a, b: (np.asarray(a) <= b) * 1.0), 2),
    "gt": (_binary(lambda a, b: (np.asarray(a) > b) * 1.0), 2), "ge": (_binary(lambda a, b: (np.asarray(a) >= b) * 1.0), 2),
    "eq": (_binary(lambda a, b: (np.asarray(a) == b) * 1.0), 2), "nq": (_binary(lambda a, b: (np.asarray(a) != b) * 1.0), 2),
    "and": (_fold(lambda a, b: (_truthy(a) & _truthy(b)) * 1.0), 1),
    "or": (_fold(lambda a, b: (_truthy(a) | _truthy(b)) * 1.0), 1),
    "not": (_unary(lambda a: (~_truthy(a)) * 1.0), 1),
    "ifthen": (_ifthen, 3), "switch": (_switch, 2), "interpolate1d": (_interpolate1d, 5),
}
OPS["pi"] = (lambda args: (lambda env: math.pi), 0)
SKIP = {"description", "documentation"}


def compile_expr(node: Node) -> Expr:
    """One element of the function language (an operation, property, value or table)."""
    tag = node.tag
    if tag in ("property", "p"):
        return property_ref(node.text, node)
    if tag in ("value", "v"):
        return constant(node.number())
    if tag in ("table", "t"):
        return compile_table(node)
    if tag == "function":
        return compile_function(node)
    if tag not in OPS:
        raise node.fail(f"function element <{tag}> is not supported")
    make, least = OPS[tag]
    args = [compile_expr(c) for c in node.children if c.tag not in SKIP]
    if len(args) < least or (tag in ("quotient", "pow", "atan2", "mod", "fmod") and len(args) != 2) \
            or (tag == "ifthen" and len(args) != 3) or (tag == "interpolate1d" and len(args) % 2 == 0):
        raise node.fail(f"<{tag}> with {len(args)} arguments")
    refs = [r for a in args for r in a.refs]
    if args and all(a.const is not None for a in args):   # fold constants once
        v = float(np.asarray(make(args)(Env(1, {}, {}))).ravel()[0])
        return Expr(lambda env: v, [], v)
    e = Expr(make(args), refs)
    e.subs = tuple(args)
    return e


def compile_function(node: Node) -> Expr:
    """A ``<function>`` element: its single operation child."""
    body = [c for c in node.children if c.tag not in SKIP]
    if len(body) != 1:
        raise node.fail(f"a function needs exactly one operation, found {len(body)}")
    return compile_expr(body[0])
