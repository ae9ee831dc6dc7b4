"""Flight-control components evaluated at steady state (no time, no memory).

At an equilibrium every filter has settled and every kinematic has reached its target, so a
component is a static map from its inputs (JSBSim-Team/jsbsim, src/models/flight_control/):
summer (sum + bias), pure_gain, scheduled_gain (gain x table x input), aerosurface_scale (the
zero-centred or linear map of FGGain.cpp, no clamping of the input), kinematic (input x last
detent unless <noscale/>, held between the first and last detent), actuator (input + bias),
lag_filter and sensor (gain 1), washout (0), lead_lag (C2/C4), second_order_filter (C3/C6),
deadband, switch (first true test, else the default) and fcs_function; then <clipto>.
Components whose steady state is not a function of their inputs (pid, integrator, distributor)
are refused when the aerodynamics needs them.
"""
from __future__ import annotations

import numpy as np

from .functions import Expr, compile_function, constant, property_ref
from .xml import Node

STEADY_KINDS = {"summer", "pure_gain", "scheduled_gain", "aerosurface_scale", "kinematic", "actuator",
                "lag_filter", "sensor", "washout_filter", "lead_lag_filter", "second_order_filter", "deadband",
                "switch", "fcs_function"}
OTHER_KINDS = {"pid", "integrator", "distributor", "accelerometer", "gyro", "magnetometer", "angle",
               "waypoint_heading", "waypoint_distance", "linear_actuator", "filter"}


def property_name(name: str) -> str:
    """A component's property: its name, lower-cased with "fcs/" in front when it has no folder
    (FGFCSComponent.cpp, mkPropertyName)."""
    if "/" in name:
        return name.strip()
    return "fcs/" + name.strip().lower().replace(" ", "-")


def _param(node: Node | None, default: float) -> Expr:
    return constant(default) if node is None else property_ref(node.text, node)


_COMPARE = {"lt": np.less, "<": np.less, "le": np.less_equal, "<=": np.less_equal,
            "gt": np.greater, ">": np.greater, "ge": np.greater_equal, ">=": np.greater_equal,
            "eq": np.equal, "==": np.equal, "ne": np.not_equal, "!=": np.not_equal, "nq": np.not_equal}


def compile_condition(node: Node) -> Expr:
    """A <test> (or <condition>) element: lines "A op B" joined by its logic, nested tests too."""
    logic = node.attrs.get("logic", "AND").upper()
    if logic not in ("AND", "OR"):
        raise node.fail(f"logic {logic!r} is not AND or OR")
    terms = []
    for line in node.text.strip().splitlines():
        parts = line.split()
        if not parts:
            continue
        if len(parts) != 3 or parts[1].lower() not in _COMPARE:
            raise node.fail(f"condition {line.strip()!r} is not 'property op value'")
        a, b = property_ref(parts[0], node), property_ref(parts[2], node)
        op = _COMPARE[parts[1].lower()]
        terms.append(Expr(lambda env, a=a, b=b, op=op: op(a(env), b(env)), a.refs + b.refs))
    terms += [compile_condition(c) for c in node.children if c.tag in ("test", "condition")]
    if not terms:
        raise node.fail("empty condition")
    join = np.logical_and if logic == "AND" else np.logical_or

    def fn(env):
        v = np.asarray(terms[0](env), dtype=bool)
        for t in terms[1:]:
            v = join(v, t(env))
        return v
    return Expr(fn, [r for t in terms for r in t.refs])


class Component:
    """One FCS component: the properties it writes, its steady-state map and its output bounds."""

    def __init__(self, node: Node):
        self.node = node
        self.kind = node.tag
        self.prop = property_name(node.attrs.get("name", ""))
        self.outputs = [self.prop] + [o.text.strip() for o in node.all("output")]
        self.inputs = [property_ref(i.text, i) for i in node.all("input")]
        clip = node.first("clipto")
        self.clip = None
        if clip is not None:
            if clip.attrs.get("type") == "cyclic":
                self.clip_error = "cyclic <clipto> is not supported"
            self.clip = (_param(clip.first("min"), -np.inf), _param(clip.first("max"), np.inf))
        self.error = None if self.kind in STEADY_KINDS else f"<{self.kind}> has no steady state aeset can evaluate"
        if getattr(self, "clip_error", None):
            self.error = self.clip_error
        if self.error is None:
            try:
                self._setup()
            except Exception as e:  # noqa: BLE001 - reported when the component is needed
                self.error = str(e)

    # -- construction -----------------------------------------------------------------
    def _setup(self):
        n, k = self.node, self.kind
        if k in ("summer",):
            self.bias = n.child_number("bias", default=0.0)
        elif k in ("pure_gain", "scheduled_gain", "aerosurface_scale"):
            self.gain = _param(n.first("gain"), 1.0)
            if k == "scheduled_gain":
                from .functions import compile_table
                self.table = compile_table(n.need("table"))
            if k == "aerosurface_scale":
                dom, rng = n.first("domain"), n.need("range")
                self.in_min = dom.child_number("min") if dom is not None else -1.0
                self.in_max = dom.child_number("max") if dom is not None else 1.0
                self.out_min, self.out_max = rng.child_number("min"), rng.child_number("max")
                zc = n.first("zero_centered")
                self.zero_centered = not (zc is not None and zc.text.strip() in ("0", "false"))
        elif k == "kinematic":
            self.detents = [s.child_number("position") for s in n.need("traverse").all("setting")]
            if len(self.detents) < 2:
                raise n.fail("a kinematic needs two settings")
            self.scale = n.first("noscale") is None
        elif k == "actuator":
            self.bias = n.child_number("bias", default=0.0)
        elif k == "lead_lag_filter":
            self.dc = n.child_number("c2", default=0.0) / n.child_number("c4", default=0.0)
        elif k == "second_order_filter":
            self.dc = n.child_number("c3", default=0.0) / n.child_number("c6", default=0.0)
        elif k == "deadband":
            self.width = n.child_number("width", default=0.0)
            self.gain = _param(n.first("gain"), 1.0)
        elif k == "switch":
            d = n.first("default")
            if d is None:
                raise n.fail("a switch without <default> keeps its last value: no steady state")
            self.default = property_ref(d.attrs.get("value", ""), d)
            self.tests = [(compile_condition(t), property_ref(t.attrs.get("value", ""), t)) for t in n.all("test")]
        elif k == "fcs_function":
            self.function = compile_function(n.need("function"))
        if k not in ("switch", "fcs_function") and len(self.inputs) < 1:
            raise n.fail("component without <input>")

    def refs(self) -> list:
        out = [r for i in self.inputs for r in i.refs]
        if self.clip:
            out += [r for c in self.clip for r in c.refs]
        for attr in ("gain", "table", "default", "function"):
            if hasattr(self, attr):
                out += getattr(self, attr).refs
        for c, v in getattr(self, "tests", []):
            out += c.refs + v.refs
        return out

    # -- steady state ----------------------------------------------------------------------
    def steady(self, env) -> np.ndarray:
        if self.error:
            raise self.node.fail(self.error)
        k = self.kind
        x = self.inputs[0](env) if self.inputs else None
        if k == "summer":
            out = sum(i(env) for i in self.inputs) + self.bias
        elif k == "pure_gain":
            out = self.gain(env) * x
        elif k == "scheduled_gain":
            out = self.gain(env) * self.table(env) * x
        elif k == "aerosurface_scale":
            out = self._scale(np.asarray(x, dtype=float)) * self.gain(env)
        elif k == "kinematic":   # np.clip without its wrapper (a -0.0 at a 0 limit comes out +0.0)
            y = x * self.detents[-1] if self.scale else x
            out = np.minimum(np.maximum(y, self.detents[0]), self.detents[-1])
        elif k == "actuator":
            out = x + self.bias
        elif k in ("lag_filter", "sensor"):
            out = x
        elif k == "washout_filter":
            out = 0.0 * x
        elif k in ("lead_lag_filter", "second_order_filter"):
            out = self.dc * x
        elif k == "deadband":
            h = 0.5 * self.width
            out = self.gain(env) * np.where(x > h, x - h, np.where(x < -h, x + h, 0.0))
        elif k == "switch":
            out = self.default(env)
            for cond, val in reversed(self.tests):   # the first true test wins
                out = np.where(cond(env), val(env), out)
        else:
            out = self.function(env)
        if self.clip is not None:
            out = np.minimum(np.maximum(out, self.clip[0](env)), self.clip[1](env))
        return out

    def _scale(self, x):
        if self.zero_centered:
            with np.errstate(divide="ignore", invalid="ignore"):
                return np.where(x > 0, x / self.in_max * self.out_max,
                                np.where(x < 0, x / self.in_min * self.out_min, 0.0))
        return self.out_min + (x - self.in_min) / (self.in_max - self.in_min) * (self.out_max - self.out_min)

    # -- inversion and bounds (controls bound to a component's output) -------------------------
    def invertible(self) -> bool:
        if self.error or len(self.inputs) != 1 or self.clip is not None:
            return False
        if self.kind in ("aerosurface_scale", "pure_gain"):
            return self.gain.const not in (None, 0.0)
        return self.kind in ("kinematic", "actuator", "lag_filter", "sensor")

    def invert(self, y):
        """The input giving output y (inside the output's range); only when ``invertible()``."""
        k = self.kind
        if k == "aerosurface_scale":
            y = y / self.gain.const
            if self.zero_centered:
                return np.where(y > 0, y / self.out_max * self.in_max, np.where(y < 0, y / self.out_min * self.in_min, 0.0))
            return self.in_min + (y - self.out_min) / (self.out_max - self.out_min) * (self.in_max - self.in_min)
        if k == "pure_gain":
            return y / self.gain.const
        if k == "kinematic":
            return y / self.detents[-1] if self.scale else y
        if k == "actuator":
            return y - self.bias
        return y

    def bounds(self) -> tuple[float, float] | None:
        """The output's fixed range, if the component defines one (clipto, range, detents)."""
        if self.clip is not None and self.clip[0].const is not None and self.clip[1].const is not None:
            return self.clip[0].const, self.clip[1].const
        if self.kind == "aerosurface_scale" and self.gain.const is not None:
            g = self.gain.const
            return min(self.out_min * g, self.out_max * g), max(self.out_min * g, self.out_max * g)
        if self.kind == "kinematic":
            return self.detents[0], self.detents[-1]
        return None


def components(roots: list[Node]) -> list[Component]:
    """Every component under the given <flight_control>/<autopilot>/<system> roots, in file order."""
    out = []
    for root in roots:
        for ch in root.all("channel"):
            for c in ch.children:
                if c.tag in STEADY_KINDS or c.tag in OTHER_KINDS:
                    out.append(Component(c))
    return out


def declared(roots: list[Node]) -> dict[str, float]:
    """<property value="..."> declarations (initial values; 0 when none is given)."""
    out = {}
    for root in roots:
        for p in root.all("property"):
            out[p.text.strip()] = float(p.attrs.get("value", 0.0))
    return out
