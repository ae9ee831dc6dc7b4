"""The panel of one tab: its GUI handles, read into a ``Form`` and written from one.

The handles are the one source of truth for the user's choices: ``read()`` builds a Form
from them (raising ``FieldError`` naming the field at fault), ``write(form)`` sets them.
A preset's x_cg, rotor override and modelling choices, which have no field, are kept in
``overrides`` with the aircraft they belong to.  The Section folder's fields and that logic
are ``section_fields.SectionFields`` (a base of ``Panel``); this module holds the rest: the
point's tools, the view's controls, a stack's layer boxes, the atlas sliders, the line's
direction, the status line, and the callback wrappers ``user`` and ``guarded``.

viser calls a handle's update callbacks for the server's own assignments too (with
``event.client`` None); the callbacks here act only on a user's edits, so writing the form
from code never triggers the logic meant for a user, and no shared "syncing" flag can
swallow a user's edit.

Numbers are text fields parsed here, so a bad value is refused with its reason at its
field (``show_error``) instead of being clamped or mangled by the browser's number input.

Order, top to bottom: the clicked point (what one reads after a click), the view (what is
shown, legend, layers), the line, the section's choices with Compute and, at the button,
the status line, progress bar and Cancel; export last.
"""
from __future__ import annotations

import functools
import logging

from aeset.engine.errors import AesetError

from .chain import FIGURES
from .form import FieldError, Form
from .section_fields import AXIS_LABELS, CUSTOM, FIELDS, Overrides, SectionFields, esc

log = logging.getLogger("aeset.app")

NO_ATLAS = "(none)"
# what the section's markers may be coloured by: the stability class, or a handling-qualities level
COLOURINGS = {"stability class": "class", "short-period level": "hq_short_period",
              "Dutch-roll level": "hq_dutch_roll"}


def user(fn):
    """Wrap a callback so it runs only for a user's edit, not for the server's own assignment."""
    def cb(event):
        if getattr(event, "client", None) is None:
            return None
        return fn(event)
    return cb


def guarded(method):
    """GUI entry points never raise: a FieldError shows at its field, an AesetError as its
    one line, anything else as one line (and the server log)."""
    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        try:
            return method(self, *args, **kwargs)
        except FieldError as e:
            self.panel.show_error(e.field, str(e))
            return self.say(str(e), error=True)
        except AesetError as e:
            return self.say(str(e).splitlines()[0] if str(e) else type(e).__name__, error=True)
        except Exception as e:  # noqa: BLE001 - a client's input must never kill the server
            log.exception("error in %s", method.__name__)
            return self.say(f"internal error ({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}); "
                            "see the server log", error=True)
    return wrapper


class Panel(SectionFields):
    def __init__(self, gui, aircraft_names, form: Form, atlas_names=()):
        self.gui = gui
        self.overrides = Overrides(form.aircraft, form.x_cg, form.h_x, tuple(sorted(form.choices.items())))
        self.errors: dict[str, object] = {}

        # the clicked point first: after a click its table is in view without scrolling
        with gui.add_folder("Point", order=10) as self.f_point:
            self.h_point = gui.add_html("<small>Click a marker in the scene.</small>")
            self.h_spectrum = gui.add_plotly(_blank(), aspect=1.2, visible=False)
            self.h_depth = gui.add_html("")  # named modes, flight figures, handling-qualities levels
            self.h_lin = gui.add_button("Export linear model (.mat)", visible=False,
                                        hint="A, B, C = I, D = 0 with names and units (SI, radians)")
            from .depth import PERTURBATIONS

            self.h_sim_kind = gui.add_dropdown("Simulate", tuple(PERTURBATIONS), initial_value="beta +1 deg",
                                               visible=False)
            self.h_sim_dur = gui.add_text("Duration (s)", "20", visible=False)
            self.h_sim_go = gui.add_button("Simulate from this point", visible=False)
            self.h_sim_fig = gui.add_plotly(_blank(), aspect=0.8, visible=False)
            self.h_to_flight = gui.add_button("View the flight", visible=False)
            self.h_to_section = gui.add_button("View the section", visible=False)
        with gui.add_folder("View", order=20) as self.f_view:
            self.h_info = gui.add_html("")
            self.h_legend = gui.add_html("")
            self.h_colour = gui.add_dropdown("Colour by", tuple(COLOURINGS), initial_value="stability class",
                                             hint="stability class, or the MIL-F-8785C level of a mode (bare airframe)")
            self.h_boundary = gui.add_checkbox("Limit boundary", False, hint="Unattainable points next to attainable "
                                               "ones, coloured by the control or state at its limit")
            self.h_unatt = gui.add_checkbox("Unattainable", True, hint="Show the unattainable grid points (grey dots)")
            self.h_curves = gui.add_checkbox("Boundaries", True, hint="Hopf, real-crossing, fold and attainability "
                                             "curves over a section; translucent surfaces in a stack")
            self.h_layer = gui.add_slider("Highlighted layer", 0, 1, 1, 0, visible=False)
            self.h_only = gui.add_checkbox("Only this layer", False, visible=False)
            self.h_faint = gui.add_slider("Other layers' colour strength", 0.0, 1.0, 0.05, 0.25, visible=False,
                                          hint="how strongly the dots of the layers other than the highlighted one "
                                               "are coloured: 0 white, 1 their full colour")
            self.h_camera = gui.add_button_group("Camera", ("reset", "top", "side"))
        with gui.add_folder("Line", order=30, expand_by_default=False) as self.f_line:
            self.h_line_axis = gui.add_dropdown("Direction", ("along axis 1", "along axis 2"), initial_value="along axis 2")
            self.h_line_go = gui.add_button("Line through the clicked point")
            self.h_events = gui.add_html("")
            self.h_line_u = gui.add_plotly(_blank(), aspect=1.1, visible=False)
            self.h_line_ev = gui.add_plotly(_blank(), aspect=1.1, visible=False)
        with gui.add_folder("Atlas", order=35, expand_by_default=bool(atlas_names)) as self.f_atlas:
            self.h_atlas = gui.add_dropdown("Atlas", (NO_ATLAS,) + tuple(atlas_names), initial_value=NO_ATLAS,
                                            hint="sections precomputed over the envelope (aeset atlas)")
            self.h_atlas_at = gui.add_markdown("")
            self.atlas_sliders: list = []
        with gui.add_folder("Section", order=40) as self.f_section:
            self._build_section(gui, aircraft_names, form)
            self.h_compute = gui.add_button("Compute / show")
            # status, progress and Cancel at the button that started the work
            self.h_msg = gui.add_html("")
            self.h_progress = gui.add_progress_bar(0.0, visible=False, animated=True)
            self.h_cancel = gui.add_button("Cancel", color="red", visible=False)
        with gui.add_folder("Export", order=50, expand_by_default=False) as self.f_export:
            self.h_h5 = gui.add_button("Section as HDF5")
            self.h_line_h5 = gui.add_button("Line as HDF5")
            self.h_line_csv = gui.add_button("Line as CSV")
            self.h_curves_csv = gui.add_button("Boundary curves as CSV")
            self.h_fig = gui.add_dropdown("Figure", FIGURES, initial_value=FIGURES[0])
            self.h_png = gui.add_button("Figure as PNG")
            self.h_html = gui.add_button("Figure as HTML")

    def colouring(self) -> str:
        return COLOURINGS.get(self.h_colour.value, "class")

    def point_tools(self, attainable: bool) -> None:
        """The clicked point's linear-model export and simulation controls (attainable points)."""
        for h in (self.h_lin, self.h_sim_kind, self.h_sim_dur, self.h_sim_go):
            h.visible = attainable
        if not attainable:
            self.h_depth.content = ""
        for h in (self.h_sim_fig, self.h_to_flight, self.h_to_section):
            h.visible = False

    def say(self, text: str, error: bool) -> None:
        color = "#c0392b" if error else "#555"
        self.h_msg.content = f"<div style='font-size:12px;color:{color};padding:0 10px'>{esc(text)}</div>"

    def busy(self, on: bool) -> None:
        if on:
            self.h_progress.value = 0.0
        self.h_progress.visible = on
        self.h_cancel.visible = on

    # -- a stack's layers -----------------------------------------------------------------
    def set_layers(self, section, layer: int, on_toggle) -> None:
        """The layer slider and one checkbox per layer for a stack; hidden for a section."""
        n = section.shape[2] if section is not None and len(section.shape) == 3 else 1
        self.h_layer.visible = self.h_only.visible = self.h_faint.visible = n > 1
        if n > 1:
            self.h_layer.max = n - 1
            self.h_layer.value = layer
        if getattr(self, "_layer_folder", None) is not None:
            self._layer_folder.remove()
        self._layer_folder, self.layer_boxes = None, []
        if n == 1:
            return
        from aeset.engine.units import display_value

        ax = section.axes[2]
        with self.f_view:
            self._layer_folder = self.gui.add_folder(f"Layers ({ax.name})", order=self.h_only.order + 0.01)
        with self._layer_folder:
            for k, v in enumerate(ax.values):
                shown, unit = display_value(ax.name, float(v))
                box = self.gui.add_checkbox(f"{shown:.4g}{unit}", True)
                box.on_update(user(lambda e, k=k, box=box: on_toggle(k, bool(box.value))))
                self.layer_boxes.append(box)

    def set_atlas(self, atlas, index, on_step) -> None:
        """One slider per swept dimension of ``atlas`` (an engine ``Atlas``; None removes them), at
        ``index``; ``on_step(dim, k)`` runs on a user's move.  Marks name the values."""
        for h in self.atlas_sliders:
            h.remove()
        self.atlas_sliders = []
        if atlas is None:
            self.h_atlas_at.content = ""
            return
        with self.f_atlas:
            for d, (name, k) in enumerate(zip(atlas.sweep_names, index)):
                values = atlas.sweep_values[name]
                labels = [atlas_value_text(name, v) for v in values]
                marks = tuple((i, t) for i, t in enumerate(labels)) if len(values) <= 7 else \
                    ((0, labels[0]), (len(values) - 1, labels[-1]))
                h = self.gui.add_slider(name, 0, max(len(values) - 1, 1), 1, int(k), marks=marks,
                                        disabled=len(values) < 2, hint=f"{name}: {', '.join(labels)}")
                h.on_update(user(lambda e, d=d, h=h: on_step(d, int(h.value))))
                self.atlas_sliders.append(h)

    def show_atlas_at(self, atlas, index) -> None:
        for h, k in zip(self.atlas_sliders, index):
            h.value = int(k)
        self.h_atlas_at.content = "<small>" + esc(", ".join(
            f"{n} = {atlas_value_text(n, atlas.sweep_values[n][k])}" for n, k in zip(atlas.sweep_names, index))) + "</small>"

    def line_axis_index(self) -> int:
        opts = list(self.h_line_axis.options)
        return opts.index(self.h_line_axis.value) if self.h_line_axis.value in opts else 1

    def set_line_axes(self, names, keep_along: str | None = None) -> None:
        """Direction choices name the section's two in-plane axes ('along alpha')."""
        opts = [f"along {n}" for n in names]
        if len(set(opts)) < 2:
            opts = [f"along axis {k + 1}: {n}" for k, n in enumerate(names)]
        want = f"along {keep_along}" if keep_along else self.h_line_axis.value
        self.h_line_axis.options = opts
        self.h_line_axis.value = want if want in opts else opts[-1]


def atlas_value_text(name: str, value) -> str:
    from aeset.engine.atlas import sweep_text

    return sweep_text(name, value)


def _blank():
    import plotly.graph_objects as go

    from .figures import white

    return white(go.Figure(layout=dict(height=10, margin=dict(l=0, r=0, t=0, b=0))))


__all__ = ["COLOURINGS", "Panel", "CUSTOM", "NO_ATLAS", "user", "guarded", "esc", "FIELDS", "AXIS_LABELS"]
