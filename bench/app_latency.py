"""Explorer latency, server side: click -> spectrum sent, and choosing a cached section -> shown.

    .venv/bin/python bench/app_latency.py [--repeat 20]

Starts an in-process Explorer on a free port, connects one real websocket client
(app/wsclient.py, the browser's protocol) and measures
- click: from sending a scene click (ScenePointerMessage) to receiving the spectrum figure
  update, over the socket; and the server's own time inside Session.click_point;
- cached section: from choosing a bundled preset / a disk-cached spec to receiving the
  status-line update (the last thing Session.show sends), and the time inside the call.
Aims (issue 5): click <= 100 ms, cached section <= 150 ms.
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from aeset.app import scene
from served import percentiles, serving, settle

AIM_CLICK = 0.100
AIM_SECTION = 0.150


def stats(xs):
    return percentiles(xs, 0.9)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=20)
    args = ap.parse_args(argv)
    with serving() as (ex, client, s):
        sec = s.section
        lay = scene.layout_for(sec)
        att = np.argwhere(sec.attainable)
        rng = np.random.default_rng(0)
        uuid = s.panel.h_spectrum._impl.uuid

        # -- click -> spectrum --------------------------------------------------------------
        wire, inside = [], []
        for k in range(args.repeat):
            i, j = att[rng.integers(len(att))]
            p = lay.positions(np.array([i]), np.array([j]))[0]
            n = client.count()
            t0 = time.perf_counter()
            client.click_scene(p + [0, 0, 10.0], (0, 0, -1.0))
            t_recv, _ = client.wait_for(lambda m: m["type"] == "GuiUpdateMessage" and m["uuid"] == uuid
                                        and "_plotly_json_str" in m["updates"], since=n)
            wire.append(t_recv - t0)
            t1 = time.perf_counter()
            s.click_point(int(i), int(j))
            inside.append(time.perf_counter() - t1)
            settle(client, 0.05)

        # -- cached section -> shown --------------------------------------------------------
        map_uuid = s.panel.h_msg._impl.uuid  # the status line: the last thing Session.show sends
        presets = [p for p in ("f16-fig6a", "f16-fig6b", "f16-fig6c", "f18-fig4a", "f14-fig8a") if ex.bundled(p)]
        sec_wire, sec_inside = [], []
        if presets:
            for k in range(max(args.repeat // 2, 4)):
                name = presets[(k + 1) % len(presets)]  # never the one shown (an unchanged figure is not resent)
                n = client.count()
                t0 = time.perf_counter()
                s.select_preset(name)
                sec_inside.append(time.perf_counter() - t0)
                t_recv, _ = client.wait_for(lambda m: m["type"] == "GuiUpdateMessage" and m["uuid"] == map_uuid, since=n)
                sec_wire.append(t_recv - t0)
                settle(client, 0.1)
        # a custom spec computed once, then chosen again from the disk cache (memory dropped)
        s.select_preset("f16-fig6a") if presets else None
        settle(client, 0.1)
        s.set_form(compute=False, aircraft="f16-sl")
        s.set_range(0, -10.0, 45.0, 40)
        s.wait(60)
        settle(client, 0.1)
        disk = []
        s.set_range(0, -10.0, 45.0, 39)
        s.wait(60)
        settle(client, 0.1)
        for k in range(6):
            ex._memory.clear()
            s.say("")  # the status line changes when the section is shown (an unchanged one is not resent)
            settle(client, 0.05)
            n = client.count()
            t0 = time.perf_counter()
            s.set_range(0, -10.0, 45.0, 40 - k % 2)
            assert s.message.startswith("cached"), s.message
            t_recv, _ = client.wait_for(lambda m: m["type"] == "GuiUpdateMessage" and m["uuid"] == map_uuid, since=n)
            disk.append(t_recv - t0)
            settle(client, 0.1)

    def line(label, xs, aim):
        med, p90 = stats(xs)
        print(f"{label:<52s} median {med * 1e3:7.1f} ms  p90 {p90 * 1e3:7.1f} ms  "
              f"aim {aim * 1e3:.0f} ms  ratio {med / aim:.2f}")

    print(f"section {sec.shape}, {len(att)} attainable markers; {args.repeat} clicks")
    line("click -> spectrum received (websocket)", wire, AIM_CLICK)
    line("click_point inside the server", inside, AIM_CLICK)
    if sec_wire:
        line(f"bundled preset -> section received ({len(presets)} presets)", sec_wire, AIM_SECTION)
        line("select_preset inside the server", sec_inside, AIM_SECTION)
    line("disk-cached spec -> section received", disk, AIM_SECTION)
    return 0


if __name__ == "__main__":
    sys.exit(main())
