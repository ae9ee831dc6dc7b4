"""Live sections: drag a flight condition or a fixed value and the attainable set follows.

The Live folder has one slider per quantity the shown section was computed at (``controls``):
Mach and altitude (unless an axis), x_cg, the engine rotor's momentum (aircraft that have one)
and each fixed maneuver parameter.  Dragging one:

- each slider message sets the tab's target (``Session.live_set``) and wakes the tab's one
  ``LiveWorker``; a message that arrives while a step computes replaces the target, so
  intermediate values are skipped and work never queues (latest value wins);
- a step is the section at the target, warm-started from the section shown
  (``compute(..., warm_start=shown, multistart=False, boundaries=False)``), applied through the
  state chain (``Chain.step_section``: a new generation, the clicked point kept) and drawn in
  place (``View.update_markers``: markers keep their positions and change class);
- when the user lets go, the page says so at once (``RELEASE_JS``: the slider and the value its
  thumb ended on, through the folder's hidden release field; the slider's last message, which
  viser's throttle may send after it, is then in hand) and the exact section at that value
  follows: from the memory or disk cache, else computed with the coarse multi-start and boundary
  curves (the cold compute's set, ``aeset.engine.warm``), shown, and stored in the cache.  A new
  target cancels it.  A pause in a drag (a page that sends releases) computes that exact section
  ahead, unshown, for the release (``LiveWorker._speculate``).  Without that message (keys, a
  page without the script) the exact section follows once no newer target has come for a rest
  (``rest_after``: viser sends a dragged slider's value at most every 50 ms, and a loaded browser
  less often, so the rest is ``RHYTHM`` times the drag's usual gap between two messages, at
  least ``REST``).

A step belongs to the section it was warm-started from: if the chain has moved on when it ends
(a preset, Compute, an atlas step), it is dropped.
"""
from __future__ import annotations

import logging
import math
import threading
import time
from collections import deque
from dataclasses import dataclass, replace

from aeset.engine.compute import SectionSpec
from aeset.engine.validity import ALTITUDE_MAX, bounds

from .form import DEFAULT_RANGES, factor
from .live_release import RELEASE_JS, RELEASE_WAIT_MS, RELEASE_WATCH_MS

log = logging.getLogger("aeset.app")
FOLDER_ORDER = 25  # after View, before Line
# the exact step waits at least this long after the last slider message for a newer one: longer
# than the browser's 50 ms throttle of a dragged slider, so that a drag's own pace never starts it
REST = 0.06
RHYTHM = 1.5    # a rest: this many times the drag's usual gap between two messages ...
REST_MAX = 0.5  # ... but never longer than this
# a page that has sent a release (RELEASE_JS) sends one for each drag: the rest is then only a
# fallback (a release lost), and a slow drag's pauses start no exact steps that the next message cancels
REST_RELEASED = 2.0
DRAG_GAP = 1.0  # a longer gap than this between two messages starts a new drag
GAPS_KEPT = 8   # the drag's gaps its usual gap is judged on (the last ones)


def rest_after(gaps) -> float:
    """How long after a slider's last message its drag counts as resting, given the drag's recent
    gaps between messages (s): ``RHYTHM`` times their 75th percentile, at most ``REST_MAX``, at
    least ``REST`` (``REST`` for a drag's first message).  A loaded browser sends a dragged
    slider's value less often than its 50 ms throttle allows; a fixed rest then took the drag's
    own pace for a rest and started exact sections in the middle of it."""
    gaps = sorted(g for g in gaps if 0.0 <= g <= DRAG_GAP)
    if not gaps:
        return REST
    usual = gaps[min(len(gaps) - 1, (3 * len(gaps)) // 4)]
    return max(REST, min(REST_MAX, RHYTHM * usual))


@dataclass(frozen=True)
class Control:
    """One slider: ``key`` 'mach', 'altitude', 'x_cg', 'h_x' or 'fixed:NAME'; range, step and
    value in display units (deg, deg/s, m, Mach, fraction of cbar, kg m^2/s).  Labels start with
    'Live': the Section folder's fields keep theirs to themselves ('Mach', 'Altitude (m)')."""

    key: str
    label: str
    lo: float
    hi: float
    step: float
    value: float


def _nice_step(span: float, parts: int = 100) -> float:
    raw = span / parts
    mag = 10 ** math.floor(math.log10(raw))
    return next(m * mag for m in (1, 2, 5, 10) if m * mag >= raw * (1 - 1e-9))


def _control(key, label, lo, hi, step, value) -> Control:
    lo, hi = min(lo, value), max(hi, value)
    return Control(key, label, float(lo), float(hi), float(step), float(value))


def controls(spec: SectionSpec, aircraft) -> list[Control]:
    """The sliders for a section computed from ``spec`` (2-D sections; none for lines, stacks)."""
    if len(spec.axes) != 2:
        return []
    on_axes = {a.name for a in spec.axes}
    out = []
    if "mach" not in on_axes and not (spec.system == "full" and "V" in spec.constraints):
        lo, hi = aircraft.mach_range
        out.append(_control("mach", "Live Mach", max(lo, 0.05), min(hi, 0.95), 0.01, spec.mach))
    if "altitude" not in on_axes:
        out.append(_control("altitude", "Live altitude (m)", 0.0, min(ALTITUDE_MAX, 15000.0), 100.0, spec.altitude))
    ref = aircraft.x_cg_ref
    x_cg = spec.x_cg if spec.x_cg is not None else aircraft.x_cg
    out.append(_control("x_cg", "Live x_cg (cbar)", max(0.05, ref - 0.15), min(0.95, ref + 0.15), 0.005, x_cg))
    if aircraft.h_x:
        h = abs(aircraft.h_x)
        out.append(_control("h_x", "Live rotor h_x (kg m²/s)", 0.0, 2 * h, _nice_step(2 * h),
                            spec.h_x if spec.h_x is not None else aircraft.h_x))
    for name, v in spec.fixed:
        f = factor(name)
        lo, hi = DEFAULT_RANGES.get(name, (v * f - 1.0, v * f + 1.0))
        b = bounds(aircraft, name)
        if b is not None:
            lo, hi = max(lo, b[0] * f), min(hi, b[1] * f)
        unit = {"omega_v": "deg/s", "turn_rate": "deg/s"}.get(name, "deg" if f != 1.0 else "")
        label = f"Live {name} ({unit})" if unit else f"Live {name}"
        out.append(_control(f"fixed:{name}", label, lo, hi, _nice_step(hi - lo), v * f))
    return out


def live_spec(base: SectionSpec, values: dict[str, float]) -> SectionSpec:
    """``base`` at the slider values ``values`` (display units, by ``Control.key``).  The title
    is dropped: a preset's title names the condition it was made at."""
    fixed = dict(base.fixed)
    changes: dict = {"title": ""}
    for key, v in values.items():
        if key.startswith("fixed:"):
            name = key[6:]
            fixed[name] = float(v) / factor(name)
        elif key in ("mach", "altitude", "x_cg", "h_x"):
            changes[key] = float(v)
        else:
            raise KeyError(key)
    return replace(base, fixed=tuple(sorted(fixed.items())), **changes)


def describe(values: dict[str, float], key: str | None = None) -> str:
    """'mach 0.43' for the slider ``key`` (or every value)."""
    keys = [key] if key is not None else list(values)
    return ", ".join(f"{k.removeprefix('fixed:')} {values[k]:.6g}" for k in keys if k in values)


class LiveWorker:
    """One thread per tab: ``request(target)`` replaces the pending target (latest wins);
    ``step(target, final)`` runs for it, then (if nothing newer waits) the final step: at once
    if the target was released (``request(target, final=True)``: the user let go), else after
    the drag's rest."""

    def __init__(self, step, name: str, prepare=None):
        self._step = step
        self._prepare = prepare  # prepare(target): the exact step's section, ahead (``_speculate``)
        self.prepared = 0  # speculative exact steps started (tests, bench)
        self._cond = threading.Condition()
        self._pending = None
        self._last = None  # the last target requested (pending, in a step, or done)
        self._released = False  # ... and the user let go at it
        self._closed = False
        self.cancel_final = threading.Event()  # set by a new target: the final step gives up
        self.cancel_step = threading.Event()  # set by a release (any value), a drop or a close: the drag step gives up
        self._thread = threading.Thread(target=self._run, name=f"aeset-live-{name}", daemon=True)
        self._started = False
        self.steps = self.finals = self.releases = 0  # steps, final steps run and releases (tests, bench)
        self.idle = threading.Event()
        self.idle.set()
        self._stamp = -math.inf  # time.monotonic() of the last request
        self.gaps: deque = deque(maxlen=GAPS_KEPT)  # the current drag's last gaps between requests (s)

    def request(self, target, final: bool = False) -> None:
        """A new target (a slider message); ``final``: the user let go at it.  A release makes
        the drag step in flight give up (``cancel_step``: the exact step, warm-started from the
        section shown, is due now); of the target in hand (the last slider message's value: the
        page sends its release after it) it only ends the rest, and an exact step running for
        it goes on.  The page names the value at once, so the slider's last message can come
        after its release: a message of the released target is then in hand, and ignored."""
        with self._cond:
            if final:
                self.releases += 1
                self.cancel_step.set()  # a drag step in flight gives up: the exact step is due now
                if target == self._last:
                    if not self._released:
                        self._released = True
                        self._cond.notify()
                    return
            elif target == self._last and self._released:
                return  # the slider's last message after its release (viser's throttle held it): in hand
            self._pending, self._last, self._released = target, target, final
            now = time.monotonic()
            gap = now - self._stamp
            if gap > DRAG_GAP:
                self.gaps.clear()  # a new drag: its own pace
            elif not final:
                self.gaps.append(gap)
            self._stamp = now
            self.cancel_final.set()
            self.idle.clear()
            if not self._started:
                self._started = True
                self._thread.start()
            self._cond.notify()

    def drop(self) -> None:
        """Forget a waiting target (another selection was shown)."""
        with self._cond:
            self._pending = self._last = None
            self.cancel_final.set()
            self.cancel_step.set()

    def close(self) -> None:
        with self._cond:
            self._closed = True
            self._pending = None
            self.cancel_final.set()
            self.cancel_step.set()
            self._cond.notify()

    def wait_idle(self, timeout: float = 30.0) -> bool:
        return self.idle.wait(timeout)

    def _take(self, block: bool, rest: bool = False, span: float | None = None):
        """The pending target (None if none): waiting for one (``block``), or (``rest``) until
        the drag has rested since the last request (``span``, else ``rest_after``, or after a
        release ``REST_RELEASED``) or was released."""
        with self._cond:
            while block and self._pending is None and not self._closed:
                self.idle.set()
                self._cond.wait()
            if span is None:
                span = REST_RELEASED if self.releases else rest_after(self.gaps)
            while rest and self._pending is None and not self._closed and not self._released:
                left = self._stamp + span - time.monotonic()
                if left <= 0:
                    break
                self._cond.wait(left)
            if self._closed:
                return None
            target, self._pending = self._pending, None
            if target is not None:
                self.cancel_final.clear()
                self.cancel_step.clear()
            return target

    def _run(self) -> None:
        while True:
            target = self._take(block=True)
            if target is None:
                return
            while target is not None:
                if not self._released:  # a drag step, then the rest (or the release) for a newer one
                    self._safe(target, False)
                    newer = None
                    if self.releases and self._prepare is not None:  # a pause: the exact step ahead
                        newer = self._take(block=False, rest=True, span=rest_after(self.gaps))
                        if newer is None:
                            self._speculate(target)
                    newer = newer if newer is not None else self._take(block=False, rest=True)
                    if newer is not None:
                        target = newer
                        continue
                if self._closed:
                    return
                self._safe(target, True)
                target = self._take(block=False)

    def _speculate(self, target) -> None:
        """A pause in a drag of a page that sends releases (no newer target for ``rest_after`` the
        drag's usual gap, the rest of a page without them): the exact step's section for the
        target, computed ahead (``prepare``) and kept, not shown, until the release (or the
        ``REST_RELEASED`` fallback) asks for it; a newer target cancels it (``cancel_final``)
        within a Newton round of its multi-start and flood.  Not at the drag's own pace: the two
        cores are the browser's too."""
        if self._prepare is None or self._released or self._closed:
            return
        self.prepared += 1
        try:
            self._prepare(target)
        except Exception:  # noqa: BLE001 - as _safe
            log.exception("live step failed")

    def _safe(self, target, final: bool) -> None:
        try:
            self._step(target, final)
        except Exception:  # noqa: BLE001 - the session reports its own errors; never kill the thread
            log.exception("live step failed")
        if final:
            self.finals += 1
        else:
            self.steps += 1




class LivePanel:
    """The Live folder: one slider per ``Control`` of the shown section, and the hidden field the
    page names a released slider in (``RELEASE_JS``)."""

    def __init__(self, gui):
        self.gui = gui
        self.folder = gui.add_folder("Live", order=FOLDER_ORDER, expand_by_default=False)
        with self.folder:
            self.h_note = gui.add_html("")
            self.h_release = gui.add_text("live release", "", visible=False)
        self.sliders: dict[str, object] = {}
        self._key: tuple = ()
        self._on_release = None
        self._release_seen = 0  # the count of the latest release message taken (the page numbers them)
        self._release_lock = threading.Lock()  # the tab's own: another tab's releases never wait on it
        self.h_release.on_update(self._released)
        from viser import _messages

        gui._websock_interface.queue_message(_messages.RunJavascriptMessage(
            source=RELEASE_JS % (self.h_release._impl.uuid, RELEASE_WAIT_MS, RELEASE_WATCH_MS)))

    def _released(self, event) -> None:
        """The page's release message: 'slider-id value count'.  viser runs callbacks on a pool of
        threads, so two releases of one mouse up (the thumb's value, then the throttle's when it
        differs) can get here in either order: one older than the latest taken is dropped, and the
        check and the request are made under one lock, so the tab ends on the page's last word."""
        if getattr(event, "client", None) is None or self._on_release is None:
            return
        parts = str(self.h_release.value).split()
        by_id = {h._impl.uuid: k for k, h in self.sliders.items()}
        try:
            key, value, count = by_id.get(parts[0]), float(parts[1]), int(parts[2])
        except (IndexError, ValueError):
            return
        if key is None:
            return
        with self._release_lock:
            if count <= self._release_seen:
                return
            self._release_seen = count
            self._on_release(key, value)

    def set_controls(self, items: list[Control], on_change, on_release=None) -> None:
        """Sliders for ``items`` (rebuilt only when their set or ranges change; else moved to the
        values); ``on_change(key, value)`` runs on a user's move, ``on_release(key, value)`` when
        the user lets go of a slider."""
        from .panel import user

        self._on_release = on_release
        key = tuple((c.key, c.lo, c.hi, c.step) for c in items)
        if key == self._key:
            for c in items:
                h = self.sliders[c.key]
                if abs(float(h.value) - c.value) > 1e-12:
                    h.value = c.value
            return
        for h in self.sliders.values():
            h.remove()
        self.sliders, self._key = {}, key
        with self.folder:
            for c in items:
                h = self.gui.add_slider(c.label, c.lo, c.hi, c.step, c.value,
                                        hint="drag: the section follows; let go: the exact section")
                h.on_update(user(lambda e, k=c.key, h=h: on_change(k, float(h.value))))
                self.sliders[c.key] = h
        self.h_note.content = ("" if items else
                               "<small>Live sliders need a 2-D section computed from a spec.</small>")


__all__ = ["RELEASE_JS", "Control", "LivePanel", "LiveWorker", "controls", "describe", "live_spec", "rest_after"]
