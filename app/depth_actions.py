"""The point level: the part of ``Session`` that selects a grid point (a click in the scene or
from code) and analyses it in depth (named modes, flight figures, handling-qualities levels),
exports its linear model, simulates from it and colours the section by handling-qualities level.

A simulation is a job that needs the point (``chain.identity("point")``): another click drops
its result.  Its figure is stored in the chain as "simulation"; its flight is drawn beside the
section (``flight.FlightView``), which stays as it is.
"""
from __future__ import annotations

import functools
import json
from dataclasses import replace

import plotly.graph_objects as go

from aeset.engine.errors import AesetError, SpecError
from aeset.engine.linear import linear_model
from aeset.engine.point import point_report, section_point
from aeset.engine.simulate import simulate

from . import figures, live_figures, scene
from .chain import point_text
from .depth import PERTURBATIONS, depth_html, simulation_figure
from .panel import COLOURINGS, guarded


SPECTRUM_TITLE = "Eigenvalues at the point"


@functools.lru_cache(maxsize=1)
def _spectrum_base() -> dict:
    """The clicked point's spectrum figure as JSON, made (and validated) by plotly once per process:
    a click refills its data (live_figures.spectrum_dict, checked against figures.spectrum_figure),
    which costs well under a millisecond where building and validating the figure took ~120 ms quiet."""
    return live_figures.spectrum_base(SPECTRUM_TITLE)


class PointDepth:
    @guarded
    def click_ray(self, origin, direction) -> str:
        sec = self.section
        if sec is None:
            return self.say("no section shown")
        idx = scene.layout_for(sec).ray_to_index(origin, direction, self.layer)
        if idx is None:
            return self.say("the click is off the section")
        return self.click_point(*idx)

    @guarded
    def click_point(self, i: int, j: int, k: int | None = None) -> str:
        """Select grid point (i, j[, k]): its table and (attainable) its spectrum go to the panel."""
        with self.lock:
            sec = self.section
            if sec is None:
                raise SpecError("no section shown")
            idx = (int(i), int(j)) if len(sec.shape) == 2 else (int(i), int(j), int(self.layer if k is None else k))
            if not all(0 <= a < n for a, n in zip(idx, sec.shape)):
                raise SpecError(f"grid point {idx} is outside the section {sec.shape}")
            self.chain.set_point(idx)  # a line job through the previous point will be dropped
            self._clear_line_panel()
            ident = self.chain.identity("point")
            self.panel.h_point.content = figures.point_html(sec, idx)
            attainable = bool(sec.attainable[idx])
            if attainable:  # figures.spectrum_figure's JSON, refilled without plotly's validation
                d = live_figures.spectrum_dict(_spectrum_base(), sec["eigenvalues"][idx], SPECTRUM_TITLE,
                                               ident.label())
                self.chain.put_figure("spectrum", ident, go.Figure(d, _validate=False))  # for exports
                self.panel.h_spectrum._plotly_json_str = json.dumps(d)  # what its figure setter sends
            self.panel.h_spectrum.visible = attainable
            self._show_depth(sec, idx)
            self.view.show_point(idx)
            self.clicks += 1
            return self.say(f"point {point_text(sec, idx)}: {figures.status_text(sec, idx)}")

    def _clear_point_panel(self) -> None:
        self.view.clear_point()
        self.panel.h_point.content = "<small>Click a marker in the scene.</small>"
        self.panel.h_spectrum.visible = False
        self.panel.point_tools(False)
        self.flight.clear()

    def _show_depth(self, sec, idx) -> None:
        """The depth of an attainable point in the panel (called under the lock by click_point)."""
        self.panel.point_tools(bool(sec.attainable[idx]))
        self.flight.clear()
        if not sec.attainable[idx]:
            return
        try:
            problem, x, u, _, _, w, v = section_point(sec, idx, extra_dirs=self.app.data_dirs)
            self.panel.h_depth.content = depth_html(point_report(problem, x, u, w, v))
        except AesetError as e:  # a section without a spec, an aircraft gone from the data folders
            self.panel.h_depth.content = f"<small>{str(e).splitlines()[0]}</small>"

    def _point(self):
        sec, idx = self.section, self.selected
        if sec is None or idx is None:
            raise SpecError("click a point first")
        if not sec.attainable[idx]:
            raise SpecError(f"the point is not attainable ({sec.reason(idx)})")
        return sec, idx

    @guarded
    def export_linear(self, fmt: str = "mat") -> str:
        """The clicked point's linear model (A, B, C = I, D = 0, names, units) as .mat, .npz or .json."""
        import tempfile
        from pathlib import Path

        with self.lock:
            sec, idx = self._point()
            problem, x, u, A, B, _, _ = section_point(sec, idx, extra_dirs=self.app.data_dirs)
            lm = linear_model(problem, x, u, A, B, info={"point": point_text(sec, idx)})
            stem = f"linear-{self.chain.identity('point').stem()}"
        with tempfile.TemporaryDirectory() as d:
            data = lm.save(Path(d) / f"model.{fmt}").read_bytes()
        return self._download(f"{stem}.{fmt}", data)

    @guarded
    def simulate_point(self, kind: str | None = None, duration: float | None = None) -> str:
        """Simulate from the clicked point (a job): the panel's choice unless given."""
        with self.lock:
            sec, idx = self._point()
            kind = kind or self.panel.h_sim_kind.value
            if kind not in PERTURBATIONS:
                raise SpecError(f"unknown simulation {kind!r}; choose one of: {', '.join(PERTURBATIONS)}")
            if duration is None:
                try:
                    duration = float(self.panel.h_sim_dur.value)
                except ValueError:
                    raise SpecError(f"duration {self.panel.h_sim_dur.value!r} is not a number of seconds") from None
            if not 0 < duration <= 600:
                raise SpecError(f"duration must be between 0 and 600 s, got {duration:g}")
            problem, x, u, _, _, w, v = section_point(sec, idx, extra_dirs=self.app.data_dirs)
            pert = PERTURBATIONS[kind](problem.system.states)
            if pert.mode:  # refuse a mode the point does not have now, in one line
                from aeset.engine.simulate import mode_push

                mode_push(problem.system.states, x, w, v, pert.mode)

        def work(progress, cancel):
            return simulate(problem, x, u, [pert], duration=duration, eigen=(w, v), dt=0.02)

        return self._start(f"simulating {kind} for {duration:g} s", work, self._apply_sim,
                           needs=self.chain.identity("point"))

    def _apply_sim(self, sim) -> str:
        ident = self.chain.identity("point")
        fig = simulation_figure(sim, subtitle=ident.label())
        self.chain.put_figure("simulation", ident, fig)
        p = self.panel
        p.h_sim_fig.figure = fig
        p.h_sim_fig.visible = p.h_to_flight.visible = p.h_to_section.visible = True
        self.last_simulation = sim
        self.flight.show(sim, "flight from " + ident.label())
        end = f"departed ({sim.departure_variable[0]} at {sim.departure_time[0]:.1f} s)" if sim.departed[0] \
            else f"{sim.t[-1]:g} s"
        return self.say(f"simulated {end}; 'View the flight' shows it beside the section")

    @guarded
    def view_flight(self) -> str:
        with self.lock:
            if not self.flight.look():
                raise SpecError("no flight yet: simulate from a point first")
        return self.say("the flight, beside the section")

    @guarded
    def view_section(self) -> str:
        with self.lock:
            self.view.frame(force=True)
        return self.say("the section")

    @guarded
    def set_colouring(self, label: str) -> str:
        """Colour the section's markers by stability class or by a handling-qualities level."""
        if label not in COLOURINGS:
            raise SpecError(f"colour by one of: {', '.join(COLOURINGS)}")
        with self.lock:
            if self.section is not None and COLOURINGS[label] != "class" and COLOURINGS[label] not in self.section.data:
                raise SpecError("this section has no handling-qualities levels")
            self.panel.h_colour.value = label
            self.view.apply_options(replace(self.view.options, colouring=COLOURINGS[label]))
            self._update_info()  # the legend of what the markers now show
        return self.say(f"coloured by {label}")


__all__ = ["PointDepth"]
