"""The selection level of a tab's state chain: presets, the panel's form, requests.

``Choosing`` is the part of ``Session`` that turns a choice (a paper preset, the form's
Compute, a spec from code) into a section or line shown at once (bundled, cached) or
computed by a job.  A new choice supersedes a running job: its result is never shown.
"""
from __future__ import annotations

from aeset.engine.compute import SectionSpec, resolve_aircraft, validate_spec
from aeset.engine.lines import compute_line
from aeset.engine.presets import get_preset

from aeset.engine.errors import SpecError

from .form import FieldError, Form, check_limits, field_of, form_for_line, host_section
from .panel import CUSTOM, NO_ATLAS, atlas_value_text, guarded


class Choosing:
    atlas = None  # the open atlas (app.atlases' AtlasStore) and the index of the section shown from it
    atlas_index: tuple | None = None

    @guarded
    def select_preset(self, name: str) -> str:
        preset = get_preset(name)
        with self.lock:
            self.panel.set_preset(name, f"{preset.figure}: {preset.description}")
            if preset.kind == "line":
                return self._line_preset(name, preset.spec)
            self._write_form(Form.from_spec(preset.spec))
            bundled = self.app.bundled(name)
            if bundled is not None:
                self.jobs.stop()  # whatever ran belongs to an older choice
                return self.show(bundled, f"bundled section {name}")
            return self.request(preset.spec)

    def _line_preset(self, name: str, spec: SectionSpec) -> str:
        """A line preset: its host section (the preset section whose plane holds it) in the
        scene and the form, then the line over it; with no host, an empty scene."""
        host = host_section(name)
        host_spec = get_preset(host).spec if host else None
        self._write_form(Form.from_spec(host_spec) if host_spec else form_for_line(spec))
        shown = self.app.bundled(host) if host else None
        if shown is None and host_spec is not None:
            shown = self.app.lookup(host_spec)
        self.jobs.stop()  # whatever ran belongs to an older choice
        if shown is not None:
            self.show(shown, f"bundled section {host}")
        elif host_spec is None:
            self._show_nothing(f"preset {name}")
        extra, app = self.app.data_dirs, self.app

        def work(progress, cancel):
            sec = shown
            if sec is None and host_spec is not None:
                sec = app.compute(host_spec, lambda f, m="": progress(0.5 * f), cancel, self._queued)
            line = app.limited(lambda: compute_line(spec, extra_dirs=extra,
                                                    progress=lambda f, m="": progress(0.5 + 0.5 * f), cancel=cancel),
                               cancel, self._queued)
            return sec, line

        def apply(result):
            sec, line = result
            if sec is not None and sec is not self.chain.section:
                self.show(sec, f"computed section {host}")
            self._apply_line(line)

        # the line belongs over the section shown now; a section computed with it needs nothing
        needs = self.chain.identity("section") if shown is not None or host is None else None
        return self._start("computing " + (f"preset {name}" if needs is not None
                                           else f"section {host} and preset {name}"), work, apply, needs=needs)

    @guarded
    def set_range(self, axis: int, start: float, stop: float, count: int | None = None) -> str:
        """Set axis ``axis`` (0, 1, or 2 for the stack) to [start, stop] in display units
        (deg, deg/s, m, Mach) with ``count`` points, then compute or show it."""
        with self.lock:
            h_name, h_rng = self.panel.h_axes[axis]
            n = count if count is not None else self.panel.read(strict=False).all_axes()[axis][3]
            h_rng.value = f"{start:g} : {stop:g} : {n:g}"
        return self.compute_form()

    @guarded
    def set_form(self, *, compute: bool = True, **changes) -> str:
        """Set panel fields by name: aircraft, system, constraints, altitude, mach, fixed
        (text), config (text: a JSBSim aircraft's 'flaps = 10; gear = 1'), axis names
        axis0/axis1/axis2, ranges range0/range1/range2 ('lo : hi : n'); then (``compute``)
        compute or show."""
        p = self.panel
        with self.lock:
            for k, v in changes.items():
                if k in ("axis0", "axis1", "axis2"):
                    p.h_axes[int(k[-1])][0].value = v
                    p.axis_changed(int(k[-1]))
                elif k in ("range0", "range1", "range2"):
                    p.h_axes[int(k[-1])][1].value = v
                elif k == "system":
                    p.h_system.value = v
                    p.system_changed()
                elif k == "constraints":
                    p.h_cset.value = v
                    p.constraints_changed()
                else:
                    {"aircraft": p.h_aircraft, "altitude": p.h_alt, "mach": p.h_mach, "fixed": p.h_fixed,
                     "config": p.h_config}[k].value = \
                        v if isinstance(v, str) else f"{v:g}"
            if "aircraft" in changes:
                self._aircraft_changed()
        return self.compute_form() if compute else self.say("form updated")

    @guarded
    def set_stack(self, name: str, start: float, stop: float, count: int, *, compute: bool = False) -> str:
        """Stack sections along ``name`` over [start, stop] (display units), ``count`` layers;
        name 'none' for a single section."""
        with self.lock:
            h_name, h_rng = self.panel.h_axes[2]
            h_name.value = name
            self.panel.axis_changed(2)
            h_rng.value = f"{start:g} : {stop:g} : {count:g}"
        return self.compute_form() if compute else self.say("stack axis set")

    @guarded
    def compute_form(self) -> str:
        with self.lock:
            self.panel.clear_errors()
            form = self.panel.read()
            if form.missing_fixed():
                raise FieldError("fixed", f"give a fixed value for {', '.join(form.missing_fixed())} (in 'Fixed')")
            spec = form.to_spec()
            self.panel.set_preset(CUSTOM)
            try:
                return self.request(spec)
            except FieldError:
                raise
            except SpecError as e:  # the engine's refusal, shown at the field it is about
                field = field_of(str(e), form)
                if field is None:
                    raise
                raise FieldError(field, str(e).splitlines()[0]) from None

    @guarded
    def show_spec(self, spec: SectionSpec) -> str:
        """A spec from code (``aeset shot``): into the panel, then shown or computed."""
        with self.lock:
            form = Form.from_spec(spec)
            check_limits(form.all_axes())
            self._write_form(form if len(spec.axes) > 1 else form_for_line(spec))
            self.panel.set_preset(CUSTOM)
            return self.request(spec)

    @guarded
    def open_atlas(self, name: str) -> str:
        """Open an atlas (``NO_ATLAS`` closes it): a slider per swept dimension and its first section.
        Its sections are read into memory by a job, so a slider step only swaps sections."""
        with self.lock:
            if name == NO_ATLAS:
                self.atlas, self.atlas_index = None, None
                self.panel.h_atlas.value = NO_ATLAS
                self.panel.set_atlas(None, (), None)
                return self.say("atlas closed")
            store = self.app.atlases.get(name)
            self.atlas, self.atlas_index = store, (0,) * len(store.atlas.shape)
            self.panel.h_atlas.value = name
            self.panel.set_atlas(store.atlas, self.atlas_index, self.step_atlas)
            msg = self._show_atlas()
            if store.preloads:
                self._start(f"reading atlas {name}", lambda progress, cancel: store.preload(progress, cancel),
                            lambda _: self.say(f"atlas {name}: every section in memory; {msg}"))
        return msg

    @guarded
    def step_atlas(self, dim: int, k: int) -> str:
        """Move the open atlas's slider ``dim`` to value number ``k``: that section, and the clicked
        grid point (if any) selected again in it."""
        with self.lock:
            if self.atlas is None:
                raise SpecError("no atlas open")
            shape = self.atlas.atlas.shape
            if not (0 <= dim < len(shape) and 0 <= k < shape[dim]):
                raise SpecError(f"atlas step ({dim}, {k}) is outside the atlas of shape {shape}")
            idx = list(self.atlas_index)
            idx[dim] = int(k)
            self.atlas_index = tuple(idx)
            return self._show_atlas()

    def _show_atlas(self) -> str:
        store, idx = self.atlas, self.atlas_index
        if not (self.jobs.busy() and self.jobs.what.startswith("reading atlas")):
            self.jobs.stop()  # a section being computed belongs to an older choice
        point = self.selected
        sec = store.section(idx)
        where = ", ".join(f"{n} = {atlas_value_text(n, store.atlas.sweep_values[n][k])}"
                          for n, k in zip(store.atlas.sweep_names, idx))
        msg = self.show(sec, f"atlas {store.name} at {where}", sync_form=True)
        self.panel.show_atlas_at(store.atlas, idx)
        self.panel.set_preset(CUSTOM)
        if point is not None and len(point) == len(sec.shape) and all(0 <= a < n for a, n in zip(point, sec.shape)):
            self.click_point(*point)
            self.say(msg)
        return msg

    def request(self, spec: SectionSpec) -> str:
        """Show ``spec`` from memory or the cache at once, else compute it in the background.
        Only aircraft of the server's own list (bundled and its --data folders) can be asked for:
        never a folder path a client chose."""
        if spec.aircraft not in self._aircraft_names():
            raise FieldError("aircraft", f"unknown aircraft {str(spec.aircraft)[:60]!r}; pick one from the list")
        ac = resolve_aircraft(spec, self.app.data_dirs)
        validate_spec(spec, ac)
        app = self.app
        if len(spec.axes) == 1:
            return self._start("computing line", lambda progress, cancel: app.limited(lambda: compute_line(
                spec, extra_dirs=app.data_dirs, progress=progress, cancel=cancel), cancel, self._queued),
                self._apply_line, needs=self.chain.identity("section"))
        hit = app.lookup(spec)
        if hit is not None:
            self.jobs.stop()
            return self.show(hit, "cached")
        return self._start("computing section",
                           lambda progress, cancel: app.compute(spec, progress, cancel, self._queued),
                           lambda sec: self.show(sec, f"computed in {sec.attrs.get('compute_seconds', 0):.2f} s"
                                                      + app.cache_note()))

    def _queued(self, text: str) -> None:
        """A job of this tab waits for a computation slot: its place, in the status line."""
        with self.lock:
            if self.jobs.busy():
                self.say(text)

    def _start(self, what: str, work, apply, *, needs=None) -> str:
        """Start a job; a running one is superseded (cancelled: its result is never shown).
        ``needs``: the chain identity the result belongs to (a line through a point needs that
        point still selected); if the chain has moved on when it ends, it is dropped."""
        with self.lock:
            self.jobs.stop()

            def apply_if_current(result):
                if needs is None or self.chain.current(needs):
                    apply(result)
                else:
                    self.jobs.dropped += 1

            self.jobs.start(what, work, apply_if_current)
            return self.say(f"{what}...")  # under the lock: the job cannot land before it


__all__ = ["Choosing"]
