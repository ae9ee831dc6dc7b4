"""One browser tab: the controller between its panel, its view, its jobs and its state chain.

A Session is built in ``@server.on_client_connect`` with that client's ``client.gui`` and
``client.scene``, so every tab has its own choices.  The rooms (docs/app-architecture.md):

    panel.Panel   GUI handles, read into / written from a Form (the one source of truth)
    view.View     scene handles of the shown section, its point and its line
    jobs.Jobs     background work; a result is applied under ``self.lock``, or never
    chain.Chain   section -> point -> line, and every figure with the identity it is for

GUI callbacks and tests call the same methods (``select_preset``, ``set_range``,
``compute_form``, ``click_point``, ``click_ray``, ``compute_line_along``, ``export_*``);
each returns the one-line message it shows and never raises.  Every change of the chain
happens under ``self.lock`` (viser runs callbacks on a thread pool; jobs run in a worker).
"""
from __future__ import annotations

import functools
import threading
from dataclasses import replace

from aeset.engine.aircraft import available_aircraft, load_aircraft
from aeset.engine.compute import SectionSpec
from aeset.engine.errors import AesetError, SpecError
from aeset.engine.lines import compute_line
from aeset.engine.section import Section

from . import figures, line_figures, motion, scene
from .chain import Chain, Later, condition_text
from .choose import Choosing
from .depth_actions import PointDepth
from .export_actions import Exporting
from .flight import FlightView
from .form import LINE_COUNT, Form, configuration_menu, line_spec
from .jobs import Jobs
from .live import LivePanel, LiveWorker
from .live_steps import LiveSteps
from .panel import CUSTOM, Panel, esc, guarded, user
from .view import View, ViewOptions

NOTHING_TO_CANCEL = " (nothing left to cancel)"  # what Cancel adds to the status line when no job runs


class Session(Choosing, PointDepth, Exporting, LiveSteps):
    def __init__(self, app, client):
        self.app = app
        self.client = client
        self.lock = threading.RLock()
        self.chain = Chain()
        self.message, self.error = "", False
        self.last_download: tuple[str, int] | None = None
        self.clicks = 0  # points selected so far (a browser test waits for its click)
        self.view = View(client)
        atlases = getattr(app, "atlases", None)
        self.flight = FlightView(client, self.lock)  # a simulated flight, beside the section
        self.last_simulation = None
        self.panel = Panel(client.gui, self._aircraft_names(), Form(), atlas_names=atlases.names if atlases else ())
        self.jobs = Jobs(self.lock, name=str(client.client_id), on_progress=self._progress, on_busy=self._busy,
                         on_cancelled=lambda: self.say("cancelled"), on_error=lambda m: self.say(m, error=True))
        self.live_panel = LivePanel(client.gui)  # the Live folder: sliders, drag -> live steps
        self.live_worker = LiveWorker(self._live_step, str(client.client_id), self._live_prepare)
        self._wire()
        self._sync_caveat()
        client.scene.on_click()(lambda event: self.click_ray(event.ray_origin, event.ray_direction))

    # -- the chain, read-only views for callers and tests --------------------------------
    section = property(lambda self: self.chain.section)
    section_source = property(lambda self: self.chain.source)
    selected = property(lambda self: self.chain.point)
    line = property(lambda self: self.chain.line)
    layer = property(lambda self: self.view.options.layer)

    def figure(self, name: str):
        """The figure ``name`` if it belongs to what the tab shows now, else None."""
        got = self.chain.figure(name)
        return None if got is None else got[1]

    # -- wiring --------------------------------------------------------------------------
    def _wire(self) -> None:
        p = self.panel
        p.h_preset.on_update(user(lambda _: None if p.h_preset.value == CUSTOM else self.select_preset(p.h_preset.value)))
        p.h_aircraft.on_update(user(lambda _: self._aircraft_changed()))
        p.h_atlas.on_update(user(lambda _: self.open_atlas(p.h_atlas.value)))
        p.h_system.on_update(user(lambda _: self._field(p.system_changed)))
        p.h_cset.on_update(user(lambda _: self._field(p.constraints_changed)))
        p.h_interp.on_update(user(lambda _: self._field(p.interpolation_changed)))
        for k, (h_name, _) in enumerate(p.h_axes):
            h_name.on_update(user(functools.partial(lambda k, _: self._field(p.axis_changed, k), k)))
        p.h_compute.on_click(lambda _: self.compute_form())
        p.h_cancel.on_click(lambda _: self.cancel())
        for h in (p.h_boundary, p.h_unatt, p.h_only, p.h_curves):
            h.on_update(user(lambda _: self.set_view()))
        p.h_layer.on_update(user(lambda _: self.set_layer(int(p.h_layer.value))))
        p.h_faint.on_update(user(lambda _: self.set_view()))
        p.h_camera.on_click(lambda e: self.set_camera(str(e.target.value)))
        p.h_line_go.on_click(lambda _: self.compute_line_along(self._line_axis_name()))
        p.h_h5.on_click(lambda _: self.export_h5())
        p.h_line_h5.on_click(lambda _: self.export_line("h5"))
        p.h_line_csv.on_click(lambda _: self.export_line("csv"))
        p.h_curves_csv.on_click(lambda _: self.export_curves())
        p.h_png.on_click(lambda _: self.export_figure(p.h_fig.value, "png"))
        p.h_html.on_click(lambda _: self.export_figure(p.h_fig.value, "html"))
        p.h_lin.on_click(lambda _: self.export_linear("mat"))
        p.h_sim_go.on_click(lambda _: self.simulate_point())
        p.h_to_flight.on_click(lambda _: self.view_flight())
        p.h_to_section.on_click(lambda _: self.view_section())
        p.h_colour.on_update(user(lambda _: self.set_colouring(p.h_colour.value)))

    @guarded
    def _field(self, fn, *args):
        with self.lock:
            fn(*args)

    def _aircraft_names(self) -> list[str]:
        """Built-in aircraft first, then the server's JSBSim models (``jsbsim:`` names) apart."""
        return (sorted(available_aircraft(self.app.data_dirs)) or ["f16-sl"]) + list(getattr(self.app, "jsbsim_names", ()))

    @guarded
    def _aircraft_changed(self) -> str:
        """A user picked another aircraft: its caveat, and the ranges clipped to its data."""
        with self.lock:
            ac = self._sync_caveat()
            clipped = self.panel.fit_to(ac) if ac is not None else []
        if clipped:
            return self.say(f"{', '.join(clipped)} range clipped to {ac.name}'s data")
        return self.message

    def _sync_caveat(self):
        try:
            name = self.panel.h_aircraft.value
            if name not in self._aircraft_names():  # only the server's own list, never a client's path
                raise SpecError(f"unknown aircraft {str(name)[:60]!r}; pick one from the list")
            ac = load_aircraft(name, extra_dirs=self.app.data_dirs)
            self.panel.h_caveat.content = f"**{ac.label}**  \n<small>{ac.caveat}</small>"
            self.panel.set_configuration(configuration_menu(ac))  # a JSBSim aircraft's flaps, gear, ...
            return ac
        except AesetError as e:
            self.panel.h_caveat.content = f"<small>{esc(e)}</small>"
            self.panel.set_configuration({})
            return None

    # -- messages and progress -----------------------------------------------------------
    def _write_form(self, form: Form) -> None:
        """The panel's fields from ``form``, and the caveat of its aircraft."""
        self.panel.write(form)
        self._sync_caveat()

    def say(self, text: str, *, error: bool = False) -> str:
        with self.lock:  # a job's message and a callback's never interleave
            self.message, self.error = text, error
            self.panel.say(text, error)
        if error:  # where the user looks in the live page (screenshots hide notifications)
            try:
                self.client.add_notification("aeset", text, color="red", auto_close_seconds=8.0)
            except Exception:  # noqa: BLE001 - a closed tab
                pass
        return text

    def _progress(self, fraction: float) -> None:
        self.panel.h_progress.value = 100.0 * fraction

    def _busy(self, on: bool, what: str) -> None:
        self.panel.busy(on)

    def busy(self) -> bool:
        return self.jobs.busy()

    def wait(self, timeout: float = 30.0) -> bool:
        return self.jobs.wait(timeout)

    @guarded
    def cancel(self) -> str:
        """Cancel the tab's job.  With none running (it ended just before: a Cancel pressed as a
        cached or quick result lands), the status line keeps saying what is shown, with the note:
        viser sends only the newest text of a status line that changed twice between two of its
        sends, so a bare "nothing to cancel" was all the browser got, and the result it had just
        shown went unannounced."""
        with self.lock:
            if self.jobs.cancel():  # its result will never be shown: cancelled now, for the user
                return self.say("cancelled")
            shown = self.message.removesuffix(NOTHING_TO_CANCEL)
            return self.say(shown + NOTHING_TO_CANCEL if shown else "nothing to cancel", error=self.error)

    def close(self) -> None:
        """The tab went away: stop its work (the server drops the session)."""
        self.jobs.stop()
        self.live_worker.close()
        self.flight.stop()
        motion.clear(self.view)  # an image still being painted is not sent to the closed tab

    # -- the section level ---------------------------------------------------------------
    def show(self, section: Section, source: str, *, sync_form: bool = False) -> str:
        """Show a section (clearing point, line and their figures); ``sync_form`` also writes
        its spec into the panel."""
        with self.lock:
            if sync_form and isinstance(section.attrs.get("spec"), dict):
                try:
                    self._write_form(Form.from_spec(SectionSpec.from_dict(section.attrs["spec"])))
                except AesetError:
                    pass
            self.chain.set_section(section, source)
            n_layers = section.shape[2] if len(section.shape) == 3 else 1
            opts = ViewOptions(unattainable=bool(self.panel.h_unatt.value), boundary=bool(self.panel.h_boundary.value),
                               layer=min(self.layer, n_layers - 1), only_layer=bool(self.panel.h_only.value),
                               layers_visible=(True,) * n_layers, curves=bool(self.panel.h_curves.value),
                               colouring=self.panel.colouring(),
                               faint=float(self.panel.h_faint.value))
            self.panel.set_layers(section, opts.layer, self.toggle_layer)
            self.panel.set_line_axes([a.name for a in section.axes[:2]])
            self.view.show(section, opts, figures.scene_title(section))
            self._clear_point_panel()
            self._clear_line_panel()
            self._update_info()
            self.chain.put_figure("stability map", self.chain.identity("section"),
                                  Later(functools.partial(figures.stability_map_figure, section, opts.layer)))
            self._live_attach(section)
            return self.say(f"{source}: {figures.section_title(section)}")

    def _show_nothing(self, source: str) -> None:
        self.chain.clear_section(source)
        self.view.show(None, ViewOptions())
        self.panel.set_layers(None, 0, self.toggle_layer)
        self._clear_point_panel()
        self._clear_line_panel()
        self.panel.h_info.content = "<small>No section preset holds this line.</small>"
        self.panel.h_legend.content = ""
        self._live_attach(None)

    def _update_info(self) -> None:
        sec = self.section
        if sec is None:
            return
        layer = self.layer if len(sec.shape) == 3 else None
        if self.view.options.colouring != "class" and self.view.options.colouring in sec.data:
            from .depth import level_legend_html

            self.panel.h_legend.content = level_legend_html(sec, self.view.options.colouring, layer)
            self.panel.h_info.content = figures.info_html(sec, condition_text(sec))
            return
        self.panel.h_legend.content = figures.legend_html(figures.class_counts(sec, layer),
                                                          boundary=bool(self.panel.h_boundary.value),
                                                          curves=figures.boundary_kinds(sec)
                                                          if self.panel.h_curves.value else (),
                                                          alternates=len(sec.alternates),
                                                          limits=self.view.surface_groups if self.panel.h_curves.value
                                                          else (), detail=scene.layout_for(sec).detail)
        self.panel.h_info.content = figures.info_html(sec, condition_text(sec))

    @guarded
    def set_view(self) -> str:
        """Checkbox choices (boundary, unattainable, only this layer): visibility only."""
        with self.lock:
            o = self.view.options
            self.view.apply_options(ViewOptions(unattainable=bool(self.panel.h_unatt.value),
                                                boundary=bool(self.panel.h_boundary.value), layer=o.layer,
                                                only_layer=bool(self.panel.h_only.value),
                                                layers_visible=o.layers_visible, curves=bool(self.panel.h_curves.value),
                                                colouring=self.panel.colouring(),
                                                faint=float(self.panel.h_faint.value)))
            self._update_info()
        return self.say("view updated")

    @guarded
    def set_camera(self, kind: str) -> str:
        """A camera button: 'reset', 'top' or 'side'."""
        with self.lock:
            if self.view.layout is None:
                raise SpecError("no section shown")
            if not self.view.aim(kind):
                raise SpecError("the browser has not reported its camera yet")
        return self.say(f"camera: {kind}")

    @guarded
    def toggle_layer(self, k: int, visible: bool) -> str:
        with self.lock:
            o = self.view.options
            if not 0 <= k < len(o.layers_visible):
                raise SpecError(f"no layer {k}")
            vis = list(o.layers_visible)
            vis[k] = bool(visible)
            self.view.apply_options(replace(o, layers_visible=tuple(vis)))
        return self.say(f"layer {k} {'shown' if visible else 'hidden'}")

    @guarded
    def set_layer(self, k: int) -> str:
        with self.lock:
            sec = self.section
            if sec is None or len(sec.shape) != 3 or not 0 <= k < sec.shape[2]:
                raise SpecError(f"no layer {k} in this section")
            o = self.view.options
            self.panel.h_layer.value = k
            self.view.apply_options(replace(o, layer=k))
            if self.selected is not None and self.selected[2] != k:  # the point was on another layer
                self.chain.clear_point()
                self._clear_point_panel()
                self._clear_line_panel()
            self._update_info()
            self.chain.put_figure("stability map", self.chain.identity("section"),
                                  Later(functools.partial(figures.stability_map_figure, sec, k)))
        return self.say(f"layer {k} highlighted")

    # -- the line level ------------------------------------------------------------------
    def _line_axis_name(self) -> str:
        sec = self.section
        return "" if sec is None else sec.axes[min(self.panel.line_axis_index(), 1)].name

    @guarded
    def compute_line_along(self, axis_name: str) -> str:
        """The line through the selected point along one of the section's in-plane axes,
        over that axis's whole range (LINE_COUNT points)."""
        with self.lock:
            sec = self.section
            if sec is None or self.selected is None:
                raise SpecError("click a point first, then ask for a line through it")
            names = [a.name for a in sec.axes[:2]]
            if axis_name not in names:
                raise SpecError(f"a line runs along {' or '.join(names)}, not {axis_name!r}")
            if "spec" not in sec.attrs:
                raise SpecError("this section has no stored spec to draw a line from")
            coords = {a.name: float(a.values[n]) for a, n in zip(sec.axes, self.selected)}
            ax = sec.axes[names.index(axis_name)]
            spec = line_spec(sec.attrs["spec"], coords, axis_name, float(ax.values[0]), float(ax.values[-1]),
                             LINE_COUNT)
            app = self.app
            return self._start(f"computing line along {axis_name}", lambda progress, cancel: app.limited(
                lambda: compute_line(spec, extra_dirs=app.data_dirs, progress=progress, cancel=cancel),
                cancel, self._queued), self._apply_line, needs=self.chain.identity("point"))

    def show_line(self, line: Section) -> str:
        with self.lock:
            return self._apply_line(line)

    def _apply_line(self, line: Section) -> str:
        self.chain.set_line(line)
        ident = self.chain.identity("line")
        u = line_figures.line_controls_figure(line, subtitle=ident.label())
        ev = line_figures.eigen_locus_figure(line, subtitle=ident.label())
        self.chain.put_figure("line: trim controls", ident, u)
        self.chain.put_figure("line: eigenvalue locus", ident, ev)
        p = self.panel
        p.h_line_u.figure, p.h_line_ev.figure = u, ev
        p.h_line_u.visible = p.h_line_ev.visible = True
        drawn = self.view.show_line(line)
        p.h_events.content = (f"<div style='font-size:12px'><b>{esc(line.attrs.get('title', ''))}</b></div>"
                              + line_figures.events_html(line))
        if drawn:  # the direction shown is the line's
            p.set_line_axes([a.name for a in self.section.axes[:2]], keep_along=line.axes[0].name)
        return self.say(f"line: {len(line.events)} event(s){', drawn in black' if drawn else ''} — see the Line folder")

    def _clear_line_panel(self) -> None:
        self.view.clear_line()
        p = self.panel
        p.h_line_u.visible = p.h_line_ev.visible = False
        p.h_events.content = ""

__all__ = ["Session", "guarded"]
