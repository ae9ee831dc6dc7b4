"""The page's side of a Live slider's release (``RELEASE_JS``, sent once per tab by ``live.LivePanel``).

It relies on viser 1.1.1's client: ``window.__viserMutable.sendMessage``, the Mantine slider root's
``id`` (the handle's uuid) and class ``.mantine-Slider-root``, its thumb's ``aria-valuenow``, and the
``GuiUpdateMessage`` shape; the browser's live tests (``tests/test_browser.py -k live``) fail if any
of them changes.
"""
from __future__ import annotations

# the page's side of a release: after a mouse (or touch) down on a slider, the mouse up (or a key's up on a
# focused slider) names the slider and the value its thumb ended on (its aria-valuenow) at once, in the
# Live folder's hidden release field (sent directly, not through viser's 50 ms throttle, which keeps one
# message of all the inputs).  The throttle may still hold the slider's last value: it leaves within
# ``RELEASE_WATCH_MS``, and if it differs from the one named (the thumb not yet redrawn) it is named
# again.  A page without the thumb's value names the last value sent once the throttle sent it (or
# after ``RELEASE_WAIT_MS``, when none was held back).  ``sendMessage`` is wrapped by a property: viser
# assigns it anew on each connection.
RELEASE_WAIT_MS = 60
RELEASE_WATCH_MS = 120
RELEASE_JS = """(function release(n) {
  const m = window.__viserMutable;
  if (!m || typeof m.sendMessage !== "function") { if (n < 300) setTimeout(() => release(n + 1), 100); return; }
  const R = window.__aesetRelease = window.__aesetRelease || {field: null, count: 0, sent: 0, early: 0};
  R.field = %r;
  if (R.installed) return;
  R.installed = true;
  const last = {};  // slider id -> the last value sent for it
  let real = m.sendMessage, down = null, held = null, timer = null, watch = null;
  const post = (id, v) => {
    if (!R.field) return;
    R.sent++;
    real({type: "GuiUpdateMessage", uuid: R.field, updates: {value: id + " " + v + " " + (++R.count)}});
  };
  const name = (id) => { clearTimeout(timer); held = null; if (id in last) post(id, last[id]); };
  const thumb = (id) => {  // the value the slider's thumb shows, or null
    const root = document.getElementById(id);
    const t = root && root.querySelector("[aria-valuenow]");
    const v = t ? parseFloat(t.getAttribute("aria-valuenow")) : NaN;
    return Number.isFinite(v) ? v : null;
  };
  const wrapped = (msg) => {
    real(msg);
    if (msg && msg.type === "GuiUpdateMessage" && msg.uuid !== R.field && msg.updates && typeof msg.updates.value === "number") {
      const id = msg.uuid, v = msg.updates.value;
      last[id] = v;
      if (held === id) name(id);
      if (watch && watch.id === id && performance.now() < watch.until && v !== watch.v) { watch.v = v; post(id, v); }
    }
  };
  Object.defineProperty(m, "sendMessage", {get: () => wrapped, set: (f) => { real = f; }, configurable: true});
  // a press ends the last release's watch: the new drag's first values are not releases
  const press = (e) => { const el = e.target && e.target.closest ? e.target.closest(".mantine-Slider-root") : null; down = el ? el.id : null; watch = null; };
  const lift = () => {
    if (!down) return;
    const id = down, v = thumb(id);
    down = null; clearTimeout(timer);
    if (!(id in last)) return;  // the slider never sent a value: nothing to let go of
    if (v === null) { held = id; timer = setTimeout(() => name(held), %d); return; }
    held = null; R.early++;
    watch = {id: id, v: v, until: performance.now() + %d};
    post(id, v);
  };
  addEventListener("mousedown", press, true); addEventListener("touchstart", press, true);
  addEventListener("mouseup", lift, true); addEventListener("touchend", lift, true);
  addEventListener("keyup", (e) => { press(e); lift(); }, true);  // arrow keys on a focused slider
})(0);"""


__all__ = ["RELEASE_JS", "RELEASE_WAIT_MS", "RELEASE_WATCH_MS"]
