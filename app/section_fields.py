"""The Section folder of a tab's panel: its fields, read into a ``Form`` and written from one.

Aircraft, system, constraint set, altitude and Mach, the axes, the fixed values, a JSBSim
aircraft's configuration (flaps, speedbrake, spoilers, gear; the field shows only for an
aircraft that has some, ``set_configuration``) and the tables' interpolation.  ``read()`` builds
a Form from the handles (raising ``FieldError`` naming the field at fault), ``write(form)`` sets
them; a bad value shows under its field (``show_error``).  The ``*_changed`` methods are the
logic a user's edit of a field runs (the session wires them, wrapped in ``panel.user``).

``SectionFields`` is a part of ``panel.Panel`` (a base class: one object holds every handle,
so the handles stay the one source of truth); it builds its handles in ``_build_section``.
"""
from __future__ import annotations

import html
from dataclasses import dataclass

from aeset.engine.presets import PRESETS
from aeset.engine.tables import INTERPOLATIONS

from .form import (MAX_LAYERS, MAX_PER_AXIS, MAX_POINTS, FieldError, Form, axis_choices, axis_text, constraint_label,
                   constraint_sets, default_axis, parse_assignments, parse_axis, parse_number)

CUSTOM = "(custom)"
AXIS_LABELS = ("Axis 1", "Axis 2", "Stack axis")
FIELDS = ("aircraft", "system", "constraints", "altitude", "mach", "axis0", "axis1", "axis2", "fixed", "config")


def esc(s) -> str:
    return html.escape(str(s))


def interpolation_text(kind: str) -> str:
    return f"<small>Tables <b>{esc(kind)}</b>: {esc(INTERPOLATIONS.get(kind, ''))}.</small>"


def configuration_text(menu: dict) -> str:
    """'offers: flaps 0..40 deg, speedbrake 0..1, gear 0..1' for the Configuration field."""
    parts = [f"{k} {lo:g}..{hi:g}{' deg' if k == 'flaps' else ''}" for k, (lo, hi) in menu.items()]
    return f"<small>This aircraft's configuration: {esc(', '.join(parts))} (0: retracted, gear up).</small>"


@dataclass
class Overrides:
    """A preset's x_cg, rotor override and modelling choices (no field), with their aircraft."""
    aircraft: str = ""
    x_cg: float | None = None
    h_x: float | None = None
    choices: tuple = ()


class SectionFields:
    """The Section folder's handles and their logic (a base of ``Panel``)."""

    def _build_section(self, gui, aircraft_names, form: Form) -> None:
        self.h_preset = gui.add_dropdown("Paper preset", (CUSTOM,) + tuple(PRESETS), initial_value=CUSTOM)
        self.h_preset_desc = gui.add_markdown("")
        names = list(aircraft_names)
        self.h_aircraft = gui.add_dropdown("Aircraft", names,
                                           initial_value=form.aircraft if form.aircraft in names else names[0],
                                           hint="aeset's built-in aircraft first, then JSBSim models (jsbsim:NAME); "
                                                "the line below is the chosen aircraft's data caveat")
        self.h_caveat = gui.add_markdown("")
        self.errors["aircraft"] = self._error_slot()
        self.h_system = gui.add_dropdown("System", ("reduced", "full"), initial_value=form.system)
        self.h_cset = gui.add_dropdown("Constraints", [constraint_label(c) for c in constraint_sets(form.system)],
                                       initial_value=constraint_label(form.constraints))
        self.errors["constraints"] = self._error_slot()
        self.h_alt = gui.add_text("Altitude (m)", f"{form.altitude:g}")
        self.errors["altitude"] = self._error_slot()
        self.h_mach = gui.add_text("Mach", f"{form.mach:g}")
        self.errors["mach"] = self._error_slot()
        self.h_axes = []
        axes = list(form.axes) + [form.stack or ("none",) + default_axis("alpha", 5)[1:]]
        for k, label in enumerate(AXIS_LABELS):
            choices = axis_choices(form.constraints)
            if k == 2:
                choices = ["none"] + choices
            name, lo, hi, n = axes[k]
            h_name = gui.add_dropdown(label, choices, initial_value=name)
            h_rng = gui.add_text(f"{label} start : stop : points", axis_text(lo, hi, n),
                                 hint="display units (deg, deg/s, m, Mach); e.g. -10 : 45 : 40")
            self.h_axes.append((h_name, h_rng))
            self.errors[f"axis{k}"] = self._error_slot()
        self.h_fixed = gui.add_text("Fixed (deg, deg/s)", form.fixed_text())
        self.errors["fixed"] = self._error_slot()
        # a JSBSim aircraft's configuration levers: shown for an aircraft that has some
        self.config_menu: dict[str, tuple[float, float]] = {}
        self.h_config = gui.add_text("Configuration", form.config_text(), visible=bool(form.config),
                                     hint="a JSBSim aircraft's levers, e.g. flaps = 10; gear = 1 (flaps in deg, "
                                          "the others 0..1; left out: retracted, gear up)")
        self.h_config_desc = gui.add_markdown("", visible=bool(form.config))
        self.errors["config"] = self._error_slot()
        self.h_interp = gui.add_dropdown("Tables", tuple(INTERPOLATIONS), initial_value=form.interpolation,
                                         hint="how the coefficient tables are read between their breakpoints")
        self.h_interp_desc = gui.add_markdown(interpolation_text(form.interpolation))
        gui.add_markdown(f"<small>Angles in deg, rates in deg/s. Limit {MAX_PER_AXIS} points per axis, "
                         f"{MAX_POINTS} in all, {MAX_LAYERS} stack layers.</small>")


    def set_configuration(self, menu: dict[str, tuple[float, float]]) -> None:
        """The configuration parameters the chosen aircraft offers ({name: (min, max)}, display
        units; ``form.configuration_menu``): the field shows for an aircraft with some, and keeps
        only the values of parameters it has."""
        self.config_menu = dict(menu)
        on = bool(menu)
        try:
            values = parse_assignments("config", "configuration", self.h_config.value, example="")
        except FieldError:
            values = {}
        # the value and text first, then shown or hidden: whoever sees the field change sees it
        # settled (a test read the old aircraft's values just after the field was hidden)
        self.h_config.value = "; ".join(f"{k} = {v:g}" for k, v in values.items() if k in menu)
        self.h_config_desc.content = configuration_text(menu) if on else ""
        self.h_config.visible = self.h_config_desc.visible = on

    def _error_slot(self):
        return self.gui.add_html("", visible=False)

    # -- errors at their field -----------------------------------------------------------
    def show_error(self, field: str | None, message: str) -> None:
        """The message under its field (all other field errors cleared); None: none shown."""
        for name, h in self.errors.items():
            on = name == field
            h.content = (f"<div style='font-size:12px;color:#c0392b;padding:0 10px 4px'>{esc(message)}</div>"
                         if on else "")
            h.visible = on

    def clear_errors(self) -> None:
        self.show_error(None, "")

    # -- the form ------------------------------------------------------------------------
    def constraints(self) -> tuple[str, ...]:
        return tuple(s.strip() for s in self.h_cset.value.split(","))

    def read(self, *, strict: bool = True) -> Form:
        """The Form the fields hold (display units).  ``strict``: every field must parse
        (FieldError names the first that does not); else bad fields keep their defaults."""
        def get(fn, default):
            try:
                return fn()
            except FieldError:
                if strict:
                    raise
                return default

        cons = self.constraints()
        alt = get(lambda: parse_number("altitude", "Altitude", self.h_alt.value), 0.0)
        mach = get(lambda: parse_number("mach", "Mach", self.h_mach.value), 0.4)
        axes = []
        for k, (h_name, h_rng) in enumerate(self.h_axes):
            if h_name.value == "none":
                axes.append(None)
                continue
            most = MAX_PER_AXIS if k < 2 else MAX_LAYERS
            lo, hi, n = get(lambda: parse_axis(f"axis{k}", AXIS_LABELS[k], h_rng.value, most=most),
                            default_axis(h_name.value)[1:])
            axes.append((h_name.value, lo, hi, n))
        same = self.h_aircraft.value == self.overrides.aircraft
        form = Form(aircraft=self.h_aircraft.value, system=self.h_system.value, constraints=cons, altitude=alt,
                    mach=mach, axes=[a for a in axes[:2] if a is not None], stack=axes[2], fixed={},
                    x_cg=self.overrides.x_cg if same else None, h_x=self.overrides.h_x if same else None,
                    interpolation=self.h_interp.value, choices=dict(self.overrides.choices) if same else {})
        get(lambda: form.set_fixed_text(self.h_fixed.value), None)
        if self.h_config.visible:
            get(lambda: form.set_config_text(self.h_config.value, self.config_menu), None)
        return form

    def write(self, form: Form) -> None:
        """Set every field from ``form`` (the server's assignment: no user callback runs)."""
        if form.aircraft in self.h_aircraft.options:
            self.h_aircraft.value = form.aircraft
        self.h_system.value = form.system
        sets = [constraint_label(c) for c in constraint_sets(form.system)]
        label = constraint_label(form.constraints)
        self.h_cset.options = sets if label in sets else sets + [label]
        self.h_cset.value = label
        self.h_alt.value = f"{form.altitude:g}"
        self.h_mach.value = f"{form.mach:g}"
        choices = axis_choices(form.constraints)
        axes = list(form.axes) + [form.stack or ("none",) + default_axis("alpha", 5)[1:]]
        for k, ((h_name, h_rng), (name, lo, hi, n)) in enumerate(zip(self.h_axes, axes)):
            h_name.options = choices if k < 2 else ["none"] + choices
            h_name.value = name
            h_rng.value = axis_text(lo, hi, n)
        self.h_fixed.value = form.fixed_text()
        self.h_config.value = form.config_text()
        self.h_interp.value = form.interpolation
        self.interpolation_changed()
        self.overrides = Overrides(form.aircraft, form.x_cg, form.h_x, tuple(sorted(form.choices.items())))
        self.clear_errors()

    def set_preset(self, name: str, description: str = "") -> None:
        self.h_preset.value = name if name in self.h_preset.options else CUSTOM
        self.h_preset_desc.content = f"<small>{esc(description)}</small>" if description else ""

    # -- field logic on a user's edit (also called by the session's set_* methods) -------
    def interpolation_changed(self) -> None:
        self.h_interp_desc.content = interpolation_text(self.h_interp.value)

    def system_changed(self) -> None:
        sets = [constraint_label(c) for c in constraint_sets(self.h_system.value)]
        self.h_cset.options = sets
        self.h_cset.value = sets[0]
        self.constraints_changed()

    def constraints_changed(self) -> None:
        choices = axis_choices(self.constraints())
        for k, (h_name, h_rng) in enumerate(self.h_axes):
            opts = choices if k < 2 else ["none"] + choices
            keep = h_name.value if h_name.value in opts else (opts[min(k, len(opts) - 1)] if k < 2 else "none")
            renamed = keep != h_name.value
            h_name.options = opts
            h_name.value = keep
            if renamed and keep != "none":
                h_rng.value = axis_text(*default_axis(keep, 5 if k == 2 else 40)[1:])
        self.refill_fixed()

    def axis_changed(self, k: int) -> None:
        """Axis ``k`` names another variable: that variable's own default range."""
        h_name, h_rng = self.h_axes[k]
        if h_name.value != "none":
            try:
                n = parse_axis("", "", h_rng.value, most=10**6)[2]
            except FieldError:
                n = 5 if k == 2 else 40
            h_rng.value = axis_text(*default_axis(h_name.value, n)[1:])
        self.refill_fixed()

    def refill_fixed(self) -> None:
        form = self.read(strict=False)
        form.refill_fixed()
        self.h_fixed.value = form.fixed_text()

    def fit_to(self, aircraft) -> list[str]:
        """Clip each axis range to ``aircraft``'s data (a user picked another aircraft: the
        previous one's alpha -20..90 deg must not stay for data valid to 45 deg).  Returns the
        names clipped."""
        from aeset.engine.validity import bounds

        from .form import factor

        clipped = []
        for k, (h_name, h_rng) in enumerate(self.h_axes):
            name = h_name.value
            b = bounds(aircraft, name) if name not in ("none", "altitude") else None
            if b is None:
                continue
            try:
                lo, hi, n = parse_axis("", "", h_rng.value, most=10**6)
            except FieldError:
                continue
            blo, bhi = b[0] * factor(name), b[1] * factor(name)
            nlo, nhi = max(lo, blo), min(hi, bhi)
            if (nlo, nhi) != (lo, hi) and nlo < nhi:
                h_rng.value = axis_text(float(f"{nlo:.6g}"), float(f"{nhi:.6g}"), n)
                clipped.append(name)
        return clipped


__all__ = ["SectionFields", "Overrides", "CUSTOM", "AXIS_LABELS", "FIELDS", "esc", "interpolation_text"]
