"""What the page shows when a user's actions overlap the server's work, read as the browser holds
it (a real in-process ``Explorer``, a real websocket client speaking the browser's protocol).

viser sends a GUI property only when it changed, and of several values set between two of its
sends only the newest (its message buffer keeps one update per element and property).  So the
page's state is not every message the server meant: these tests read the element's properties as
the client ends up holding them (``ViserClient.props``).

Seen (bench/app_load.py, issue 10 item 13): Compute on a cached grid and then Cancel 0.05-0.3 s
later left the status line at "nothing to cancel": the section had been shown ("cached: ...") but
that line was replaced before viser sent it, and the tab looked as if the compute had been dropped.
"""
from __future__ import annotations

import json
import re
import time

import numpy as np
import pytest

from aeset.app import figures, scene
from aeset.app.session import NOTHING_TO_CANCEL

from conftest import settle, wait_until
from test_live_app import _norm

DELAYS = (0.0, 0.02, 0.05, 0.1, 0.2, 0.3)  # s between Compute and Cancel (the bench: 0.05-0.3)
CACHED = ((8, 8), (8, 9), (9, 8))  # small alpha x beta grids over the default section's ranges
RESULT = ("cached", "computed")


def _uuid(handle) -> str:
    return handle._impl.uuid


def _text(html: str) -> str:
    return re.sub(r"<[^>]+>", "", html)


def _ranges(client, n_alpha: int, n_beta: int) -> None:
    client.set_value("Axis 1 start : stop : points", f"-10 : 45 : {n_alpha}")
    client.set_value("Axis 2 start : stop : points", f"-20 : 20 : {n_beta}")


def _page_says(client, uuid, text, timeout=60.0) -> str:
    """The status text the page holds, once it is ``text`` (a liveness bound, generous)."""
    t0 = time.monotonic()
    while (held := _text(client.props(uuid).get("content", ""))) != text:
        assert time.monotonic() - t0 < timeout, f"the page says {held!r}, the server {text!r}"
        time.sleep(0.05)
    return held


def _settled(client, session, timeout=120.0) -> None:
    """The tab's job ended and nothing more reaches the page (a liveness bound, generous)."""
    assert session.wait(timeout), "the tab's job did not end"
    settle(client, quiet=0.5, timeout=timeout)


@pytest.mark.parametrize("cached", [True, False], ids=["cached", "computed"])
def test_compute_then_cancel_always_ends_in_a_stated_state(explorer, tab, cached):
    """Compute, then Cancel after each of DELAYS: the status line the page holds at the end either
    says "cancelled" (and the scene keeps the section it had) or names the result, and the section
    the server shows is then the requested grid.  Never a bare "nothing to cancel" with a result
    shown unannounced (the old behaviour, on cached grids nearly every time)."""
    client, session = tab
    msg = _uuid(session.panel.h_msg)
    if cached:
        for na, nb in CACHED:  # into the cache first, without a Cancel
            _ranges(client, na, nb)
            settle(client)
            client.click_button("Compute / show")
            wait_until(lambda: session.section.shape == (na, nb) and not session.busy(), 120)
        _settled(client, session)
    outcomes = []
    for k, delay in enumerate(DELAYS):
        na, nb = CACHED[k % len(CACHED)] if cached else (10 + k, 8)
        _ranges(client, na, nb)
        settle(client)
        before = session.section
        client.click_button("Compute / show")
        time.sleep(delay)
        client.click_button("Cancel")
        wait_until(lambda: not session.busy() and session.message.startswith(RESULT + ("cancelled", "nothing to cancel")),
              120)
        _settled(client, session)
        shown = _page_says(client, msg, session.message)  # the page holds the server's last word
        if shown.startswith("cancelled"):
            assert session.section is before, f"cancelled at {delay} s, yet another section is shown"
        else:
            assert shown.startswith(RESULT), f"Compute then Cancel at {delay} s left the page saying {shown!r}"
            assert session.section.shape == (na, nb)
        outcomes.append((delay, (na, nb), shown[:60]))
    if cached:  # a cached grid is shown within the Compute's callback: the Cancel finds nothing to stop
        assert all(o[2].startswith("cached") for o in outcomes), outcomes
        assert session.message.endswith(NOTHING_TO_CANCEL)


def test_cancel_with_nothing_running_keeps_what_the_status_said(explorer, tab):
    client, session = tab
    msg = _uuid(session.panel.h_msg)
    said = session.message
    assert said.startswith("bundled section")
    assert session.cancel() == said + NOTHING_TO_CANCEL
    assert session.cancel() == said + NOTHING_TO_CANCEL  # said once, however often pressed
    _page_says(client, msg, said + NOTHING_TO_CANCEL)


def test_the_page_holds_the_clicked_points_spectrum(explorer, tab):
    """A click's spectrum as the page holds it, through a repeated click (nothing is re-sent: the
    figure did not change) and a preset round trip (only its visibility is re-sent: the same
    figure as before).  The load bench waited for a new figure and counted such a click an error;
    it now waits for this state."""
    client, session = tab
    spec = _uuid(session.panel.h_spectrum)
    sec = session.section
    att = np.argwhere(sec.attainable)
    a, b = tuple(att[len(att) // 3]), tuple(att[2 * len(att) // 3])

    def click(idx):
        clicks = session.clicks
        p = scene.layout_for(session.section).positions(np.array([idx[0]]), np.array([idx[1]]))[0]
        client.click_scene(p + [0, 0, 10.0], (0, 0, -1.0))
        wait_until(lambda: session.clicks > clicks, 60)
        wait_until(lambda: client.props(spec).get("visible") is True and json.loads(client.props(spec)[
            "_plotly_json_str"]) == json.loads(session.panel.h_spectrum._plotly_json_str), 60)
        assert session.selected == idx
        return client.props(spec)["_plotly_json_str"]

    fig_a = click(a)
    # what is drawn is the figure plotly builds and validates (the click refills its JSON without
    # validation: figures.spectrum_figure took ~120 ms of a click quiet), and so is what is exported
    want = json.loads(figures.spectrum_figure(sec["eigenvalues"][a], title="Eigenvalues at the point",
                                              subtitle=session.chain.identity("point").label()).to_json())
    assert _norm(json.loads(fig_a)) == _norm(want)  # equal numbers, whether sent as lists or typed arrays
    assert _norm(json.loads(session.figure("spectrum").to_json())) == _norm(want)
    n = client.count()
    assert click(a) == fig_a
    settle(client)
    assert client.find(lambda m: m.get("uuid") == spec, since=n) == []  # nothing re-sent for the same point
    assert click(b) != fig_a
    other = next(p for p in ("f16-fig6b", "f16-fig6c") if explorer.bundled(p) is not None)
    first = session.section_source.removeprefix("bundled section ")
    session.select_preset(other)
    session.select_preset(first)
    wait_until(lambda: client.props(spec)["visible"] is False, 60)  # a new section clears the point
    assert click(a) == fig_a
