"""The explorer under hostile or unlucky use, as a real server on a free port driven by real
websocket clients (app/wsclient.py, the browser's protocol): client-chosen paths, malformed
messages, early disconnects, a full cache, a broken bundled file, concurrent computations."""
from __future__ import annotations

import logging
import os
import shutil
import subprocess
import time

import msgspec
import pytest
from viser import _messages

from aeset.app.serve import SECTIONS_DIR, Explorer
from aeset.engine.compute import AxisSpec, SectionSpec
from aeset.engine.units import DEG

from conftest import free_port, open_tab, wait_until  # the explorer and tab fixtures are conftest's too


@pytest.fixture()
def server_log(caplog):
    caplog.set_level(logging.INFO)
    return caplog


def _no_tracebacks(caplog):
    bad = [r for r in caplog.records if r.exc_info or "Traceback" in r.getMessage()]
    assert bad == [], [r.getMessage() for r in bad]


# -- client-chosen paths ----------------------------------------------------------------------

def test_aircraft_dropdown_takes_only_the_servers_names(explorer, tab, tmp_path, aircraft_copy, server_log):
    """Seen: setting the Aircraft dropdown to an absolute or ../../ path of a folder with an
    aircraft.json loaded it (its fingerprint read every file there) and wrote the section next
    to that folder, outside the cache."""
    client, session = tab
    folder, doc, save = aircraft_copy("f16-sl", "evil")
    before = sorted(p.name for p in folder.parent.parent.rglob("*"))
    for value in (str(folder), os.path.relpath(folder, os.getcwd()), "../../" + folder.name):
        n = len(server_log.records)
        client.set_value("Aircraft", value)
        wait_until(lambda: any("not one of the choices" in r.getMessage() for r in server_log.records[n:]))
        wait_until(lambda: "not one of the choices" in session.message)
        assert session.error and session.panel.h_aircraft.value != value
    session.set_form(aircraft=str(folder))  # the same through the session method the GUI calls
    assert "unknown aircraft" in session.message and session.error
    assert sorted(p.name for p in folder.parent.parent.rglob("*")) == before  # nothing written there
    assert client.ws.state.name == "OPEN"
    _no_tracebacks(server_log)


# -- malformed messages from the client ---------------------------------------------------------

def _send_raw(client, obj):
    client.ws.send(msgspec.msgpack.encode(obj))


def test_hostile_messages_are_one_log_line_and_keep_the_connection(explorer, tab, server_log):
    """Seen: tracebacks in the server log for a NaN or 'abc' value, start 'a', an unknown
    property, System 'bogus', and an unknown message type that also closed the tab (1011)."""
    client, session = tab
    uuid_sys = client.gui_uuid("System")
    uuid_fixed = client.gui_uuid("Fixed (deg, deg/s)")
    cases = [
        _messages.GuiUpdateMessage(uuid_sys, {"value": "bogus"}),
        _messages.GuiUpdateMessage(uuid_sys, {"bogus_property": 1}),
        _messages.GuiUpdateMessage(uuid_fixed, {"value": 12.5}),
        _messages.GuiUpdateMessage(uuid_fixed, {"value": "x" * 2_000_000}),  # seen: a 2 MB Fixed text accepted
    ]
    for m in cases:
        n = len(server_log.records)
        client.send(m)
        wait_until(lambda: any("dropped a GUI update" in r.getMessage() for r in server_log.records[n:]))
    _send_raw(client, {"type": "NoSuchMessage", "x": 1})
    _send_raw(client, {"type": "ScenePointerMessage", "event_type": "click"})  # fields missing
    wait_until(lambda: sum("does not decode" in r.getMessage() for r in server_log.records) >= 2)
    for origin in ((float("nan"), 0.0, 20.0), (float("inf"), 0.0, 20.0)):
        client.click_scene(origin, (0.0, 0.0, -1.0))
    _send_raw(client, {"type": "ScenePointerMessage", "event_type": "click", "ray_origin": ["abc", 0, 1],
                       "ray_direction": [0, 0, -1], "screen_pos": [[0.5, 0.5]], "modifier": None})
    time.sleep(1.0)  # the clicks above are answered asynchronously
    for rng in ("a : 45 : 40", "nan : 45 : 40", "0 : 45 : abc"):
        assert "number" in session.set_form(range0=rng)
    assert session.panel.h_system.value in ("reduced", "full")
    assert len(session.panel.h_fixed.value) < 1000
    assert client.ws.state.name == "OPEN" and not client._closed
    session.set_form(compute=False, range0="-10 : 45 : 12")  # the tab still works
    n = session.jobs.applied
    client.click_button("Compute / show")
    wait_until(lambda: session.jobs.applied > n or "cached" in session.message)
    assert not session.error, session.message
    _no_tracebacks(server_log)


# -- the disk and bundled files ---------------------------------------------------------------

def test_full_cache_the_server_shows_the_result_uncached_and_says_so(tmp_path, server_log):
    """Seen: aeset-serve --cache <full dir> died with a segfault in libhdf5 when a tab computed."""
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root (CI runs as root)")
    disk = tmp_path / "disk"
    disk.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(disk)], capture_output=True, text=True)
    if r.returncode:
        pytest.skip(f"mounting a tmpfs was refused here: {r.stderr.strip()}")
    try:
        fd = os.open(disk / "fill", os.O_WRONLY | os.O_CREAT)
        try:
            while True:
                os.write(fd, b"\0" * 4096)
        except OSError:
            pass
        finally:
            os.close(fd)
        ex = Explorer(port=free_port(), cache_dir=disk)
        try:
            client, session = open_tab(ex)
            spec = SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                               (AxisSpec("alpha", -10 * DEG, 45 * DEG, 20), AxisSpec("beta", -20 * DEG, 20 * DEG, 18)),
                               fixed=(("omega_v", 10 * DEG),))
            session.request(spec)
            wait_until(lambda: "computed" in session.message)
            assert "not cached" in session.message and "no space left on device" in session.message
            assert session.section.shape == (20, 18)
            client.click_scene((5.0, 5.0, 20.0), (0.0, 0.0, -1.0))  # still serving
            wait_until(lambda: session.clicks >= 1)
            client.close()
        finally:
            ex.stop()
        assert sorted(p.name for p in disk.iterdir()) == ["fill"]
        _no_tracebacks(server_log)
    finally:
        subprocess.run(["umount", "-l", str(disk)], capture_output=True)


def test_a_broken_bundled_file_does_not_stop_the_tabs(tmp_path, server_log):
    """One bundled section that fails its checks is ignored (one log line); every tab still
    builds its panel and shows the next bundled section."""
    import h5py

    from aeset.engine.section_checks import seal

    d = tmp_path / "sections"
    shutil.copytree(SECTIONS_DIR, d)
    with h5py.File(d / "f16-fig6a.h5", "r+") as f:
        f.attrs["condition"] = "x"
    image = bytearray((d / "f16-fig6a.h5").read_bytes())
    if image[512:520] == b"\x89HDF\r\n\x1a\n":  # a bundled file written with a checksum: a valid one
        seal(image)
        (d / "f16-fig6a.h5").write_bytes(image)
    ex = Explorer(port=free_port(), cache_dir=tmp_path / "cache", sections_dir=d)
    try:
        assert ex.default_source == "bundled section f18-fig4a"
        clients = [open_tab(ex) for _ in range(2)]
        for _, s in clients:
            assert s.section is not None
        assert any("ignoring bundled section" in r.getMessage() and "attribute condition" in r.getMessage()
                   for r in server_log.records)
        for c, _ in clients:
            c.close()
    finally:
        ex.stop()
    _no_tracebacks(server_log)


# -- bounded concurrency --------------------------------------------------------------------------

def test_computations_are_limited_per_server_and_queued_tabs_see_their_place(tmp_path):
    """Seen: 6 tabs ran 6 concurrent 100 x 100 jobs."""
    ex = Explorer(port=free_port(), cache_dir=tmp_path / "cache", max_computations=2)
    try:
        tabs = [open_tab(ex) for _ in range(5)]
        seen = []
        for k, (_, s) in enumerate(tabs):
            spec = SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                               (AxisSpec("alpha", -10 * DEG, 45 * DEG, 45), AxisSpec("beta", -20 * DEG, 20 * DEG, 45)),
                               fixed=(("omega_v", (5 + k) * DEG),))
            s.request(spec)
        t0 = time.monotonic()
        while any(s.busy() for _, s in tabs) and time.monotonic() - t0 < 300:
            seen += [s.message for _, s in tabs if s.message.startswith("queued")]
            assert ex.slots.running <= 2
            time.sleep(0.02)
        assert not any(s.busy() for _, s in tabs)
        assert ex.slots.peak == 2
        assert any("queued: 3 in line" in m or "queued: 2 in line" in m for m in seen), seen[:5]
        for k, (_, s) in enumerate(tabs):  # every tab shows its own section
            assert s.section.shape == (45, 45)
            assert s.section.attrs["fixed"]["omega_v"] == pytest.approx((5 + k) * DEG)
        for c, _ in tabs:
            c.close()
    finally:
        ex.stop()
