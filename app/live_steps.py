"""The live part of a tab's controller: slider moves -> warm-started steps -> the state chain.

``LiveSteps`` is the part of ``Session`` that the Live folder drives (``app/live.py`` says
what a drag does).  ``live_set`` runs on viser's callback threads and only records the target;
``_live_step`` runs in the tab's ``LiveWorker`` thread, computes outside the lock and applies
under it, through ``Chain.step_section``, only while the chain still shows the section the
step was warm-started from.
"""
from __future__ import annotations

import math
import threading
from dataclasses import replace

from aeset.engine.aircraft import load_aircraft
from aeset.engine.compute import Cancelled, SectionSpec, compute, resolve_aircraft
from aeset.engine.curves import add_boundaries
from aeset.engine.errors import AesetError, SpecError
from aeset.engine.warm import point_analysis_data

from . import figures, live_figures
from .chain import Later
from .form import Form
from .live import controls, describe, live_spec
from .live_scene import keep_programs, redraw_curves
from .panel import CUSTOM, guarded


class LiveSteps:
    live_base: SectionSpec | None = None  # the spec the sliders vary (the shown selection's)
    live_values: dict = {}  # slider key -> display value
    live_token = 0  # bumped by every selection shown: a drag's target carries the one it was made for
    live_aircraft = None  # the base spec's aircraft data, loaded once for the drag steps
    _live_ahead = None  # (target, section identity, analysis, section): an exact step computed ahead

    def _live_attach(self, section) -> None:
        """A section shown by a selection (not a live step): its sliders; no live target left."""
        self.live_worker.drop()
        self.live_token += 1  # a target of the old sliders is stale
        base, items = None, []
        spec = section.attrs.get("spec") if section is not None else None
        if isinstance(spec, dict) and len(section.shape) == 2:
            try:
                base = SectionSpec.from_dict(spec)
                self.live_aircraft = load_aircraft(base.aircraft, extra_dirs=self.app.data_dirs,
                                                   interpolation=base.interpolation, choices=dict(base.choices))
                items = controls(base, resolve_aircraft(base, loaded=self.live_aircraft))
            except AesetError:
                base, items = None, []
        self.live_base = base if items else None
        self.live_values = {c.key: c.value for c in items}
        self.live_panel.set_controls(items, self.live_set, self.live_release)
        if items and self.view.layout is not None:
            keep_programs(self.view)

    @guarded
    def live_set(self, key: str, value: float) -> str:
        """A live slider moved to ``value`` (display units): the section follows (``app/live.py``)."""
        return self._live_target(key, value, False)

    @guarded
    def live_release(self, key: str, value: float) -> str:
        """The user let go of a live slider at ``value``: its exact section, at once."""
        return self._live_target(key, value, True)

    def _live_target(self, key: str, value: float, final: bool) -> str:
        with self.lock:
            if self.live_base is None or key not in self.live_values:
                raise SpecError(f"no live slider {key!r} for the section shown")
            if not math.isfinite(value):
                raise SpecError(f"{key}: the value must be finite")
            self.live_values[key] = float(value)
            self.jobs.stop()  # whatever was computing belongs to an older choice
            self.live_worker.request((dict(self.live_values), key, self.live_token), final)
            return self.message

    def live_wait(self, timeout: float = 30.0) -> bool:
        """Until the drag's last target has its exact section (or failed): tests, bench."""
        return self.live_worker.wait_idle(timeout)

    def _live_prepare(self, target) -> None:
        """The exact section at a drag step's target, computed while the worker waits for a newer
        target or the release (``LiveWorker._speculate``) and kept for the exact step at that target
        while the chain still shows the section it was warm-started from; a newer target cancels it."""
        values, key, token = target
        with self.lock:
            shown, needs, base = self.chain.section, self.chain.identity("section"), self.live_base
            analysis = self.view.options.colouring != "class"
            if token != self.live_token or base is None or shown is None:
                return
        spec = live_spec(base, values)
        app, cancel = self.app, self.live_worker.cancel_final
        if app.lookup(spec) is not None:
            return
        ac = resolve_aircraft(spec, loaded=self.live_aircraft)
        try:
            sec = app.limited(lambda: compute(spec, aircraft=ac, warm_start=shown, cancel=cancel, boundaries=False,
                                              point_analysis=analysis), cancel)
        except (Cancelled, AesetError):
            return
        with self.lock:
            if token == self.live_token and self.chain.current(needs) and not cancel.is_set():
                self._live_ahead = (target, needs, analysis, sec)

    def _live_step(self, target, final: bool) -> None:
        values, key, token = target
        with self.lock:
            shown, needs, base = self.chain.section, self.chain.identity("section"), self.live_base
            analysis = self.view.options.colouring != "class"  # a level colouring needs the point analysis
            if token != self.live_token or base is None or shown is None:  # sliders of another selection
                return
            ahead, self._live_ahead = self._live_ahead, None
            if ahead is not None and not (ahead[0] == target and self.chain.current(ahead[1]) and ahead[2] == analysis):
                ahead = None  # computed for another target or from another section
        spec = live_spec(base, values)
        app, cancel = self.app, self.live_worker.cancel_final
        hit = False
        try:
            if final:
                sec = app.lookup(spec)
                hit = sec is not None
                if sec is None and ahead is not None:  # computed ahead, while the worker waited
                    sec = ahead[3]
                if sec is None:  # the exact set: multi-start, as a cold compute; point analysis and curves follow
                    ac = resolve_aircraft(spec, loaded=self.live_aircraft)
                    sec = app.limited(lambda: compute(spec, aircraft=ac, warm_start=shown, cancel=cancel,
                                                      boundaries=False, point_analysis=analysis), cancel)
            else:  # a drag step: no multi-start, curves or (unless a level colours the markers) point analysis
                ac = resolve_aircraft(spec, loaded=self.live_aircraft)
                sec = app.limited(lambda: compute(spec, aircraft=ac, warm_start=shown, multistart=False,
                                                  boundaries=False, point_analysis=analysis,
                                                  cancel=self.live_worker.cancel_step), self.live_worker.cancel_step)
        except Cancelled:
            return
        except AesetError as e:
            with self.lock:
                if token == self.live_token and self.chain.current(needs):
                    self.say(f"{describe(values, key)}: {str(e).splitlines()[0]}", error=True)
            return
        with self.lock:
            stale = cancel.is_set() if final else self.live_worker.cancel_step.is_set()
            if token != self.live_token or not self.chain.current(needs) or stale:
                return  # another selection meanwhile, or a newer target than this exact section (or a release)
            self._show_step(sec, spec, values, key, final, hit)
            needs = self.chain.identity("section")
        if final and not hit:
            self._live_curves(sec, spec, values, key, needs, cancel)

    def _live_curves(self, sec, spec, values, key, needs, cancel) -> None:
        """After an exact section is shown: its point analysis (a clicked point's panel then gets
        its modes and levels) and its boundary curves, drawn when located (unless a newer target
        came), then the complete section goes to the caches."""
        app = self.app
        ac = resolve_aircraft(spec, loaded=self.live_aircraft)
        try:
            if sec.attrs.get("point_analysis", 1) == 0:
                data = app.limited(lambda: point_analysis_data(sec, spec, ac), cancel)
                with self.lock:
                    if cancel.is_set() or not self.chain.current(needs):
                        return
                    sec.data.update(data)
                    del sec.attrs["point_analysis"]
                    if self.chain.point is not None:
                        self.click_point(*self.chain.point)  # its modes, flight figures and levels
            app.limited(lambda: add_boundaries(sec, spec, aircraft=ac), cancel)
        except (Cancelled, AesetError):
            return
        with self.lock:
            if cancel.is_set() or not self.chain.current(needs):
                return
            redraw_curves(self.view, sec)
            self.say(f"exact {describe(values, key)}: {int(sec.attainable.sum())} of {sec.attainable.size} "
                     f"attainable, boundary curves drawn")
        done = replace(sec, jacobian_inverses=None, seed_slope=None, front_tries=None)  # the caches keep the section, not the solver's state
        app._remember(spec, done)
        threading.Thread(target=app.cache.store, args=(spec, done), daemon=True).start()

    def _live_point(self, sec, idx, final: bool = False) -> None:
        """The clicked point during a drag (or on an exact section not yet complete, ``final``):
        its table and spectrum at the step (the spectrum refilled, ``live_figures``); modes, flight
        figures and levels wait for the exact section's point analysis."""
        p = self.panel
        p.h_point.content = figures.point_html(sec, idx)
        attainable = bool(sec.attainable[idx])
        if attainable:
            if getattr(self, "_spectrum_base", None) is None:
                self._spectrum_base = live_figures.spectrum_base()
            live_figures.show_spectrum(p.h_spectrum, self._spectrum_base, sec.eigenvalues_at(idx),
                                       "Eigenvalues at the point", self.chain.identity("point").label())
        p.h_spectrum.visible = attainable
        later = "being computed" if final else "when you let go"
        p.h_depth.content = f"<small>Modes, flight figures and levels: {later}.</small>" if attainable else ""

    def _show_step(self, sec, spec, values, key, final: bool, hit: bool) -> str:
        """Under the lock: the step's section in the chain, the scene (in place) and the panel."""
        word = "exact" if final else "live"
        self.chain.step_section(sec, f"{word} {describe(values, key)}")
        if not self.view.update_markers(sec, figures.scene_title(sec) if final else None):
            raise SpecError("a live step must keep the grid")  # cannot happen: the base spec's grid
        self._clear_line_panel()
        point = self.chain.point
        if point is not None and final and sec.attrs.get("point_analysis", 1):
            self.click_point(*point)  # its table, spectrum and depth at the new condition
        elif point is not None:
            self._live_point(sec, point, final)
        self._update_info()
        if final:
            self.chain.put_figure("stability map", self.chain.identity("section"),
                                  Later(lambda: figures.stability_map_figure(sec, 0)))
            self._write_form(Form.from_spec(spec))  # the Section folder names what is shown
            self.panel.set_preset(CUSTOM)
        n = int(sec.attainable.sum())
        return self.say(f"{word} {describe(values, key)}: {n} of {sec.attainable.size} attainable"
                        + (" (cached)" if hit else ""))


__all__ = ["LiveSteps"]
