"""Explorer latency of an atlas slider step: from the browser's slider message to the new section
received, over a real websocket (app/wsclient.py, the browser's protocol), and the server's own
time inside ``Session.step_atlas``.  The bundled atlas f16-envelope (5 Mach x 3 altitudes of
40 x 40 sections), every section read into memory when it is opened (as the explorer does).
Aim (issue 14): the section follows within 150 ms a step.

    .venv/bin/python bench/app_atlas.py [--repeat 30]
"""
from __future__ import annotations

import argparse
import os
import sys
import time

from viser import _messages

from served import percentiles, serving, settle

AIM = 0.150


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=30)
    args = ap.parse_args(argv)
    load = os.getloadavg()[0]
    with serving(0.2) as (ex, client, s):
        s.open_atlas("f16-envelope")
        s.wait(120)
        settle(client)
        at = s.atlas.atlas
        sliders = {name: client.gui_uuid(name, "GuiSliderMessage") for name in at.sweep_names}
        done_uuid = s.panel.h_atlas_at._impl.uuid  # the last update of a step
        wire, inside = [], []
        for k in range(args.repeat):
            dim = k % len(at.shape)
            name = at.sweep_names[dim]
            value = (s.atlas_index[dim] + 1) % at.shape[dim]
            n = client.count()
            t0 = time.perf_counter()
            client.send(_messages.GuiUpdateMessage(sliders[name], {"value": value}))
            t_recv, _ = client.wait_for(lambda m: m["type"] == "GuiUpdateMessage" and m["uuid"] == done_uuid, since=n)
            wire.append(t_recv - t0)
            settle(client, 0.05)
            # the same step called in the server (a GUI callback calls exactly this)
            t1 = time.perf_counter()
            s.step_atlas(dim, (s.atlas_index[dim] + 1) % at.shape[dim])
            inside.append(time.perf_counter() - t1)
            settle(client, 0.05)
    print(f"atlas {at.shape} of {at.axes[0].values.size} x {at.axes[1].values.size} sections; {args.repeat} steps; "
          f"load average {load:.2f} on {os.cpu_count()} cores")
    for label, xs in (("slider step -> section received (websocket)", wire), ("step_atlas inside the server", inside)):
        med, p90 = percentiles(xs, 0.9)
        print(f"{label:<48s} median {med * 1e3:7.1f} ms  p90 {p90 * 1e3:7.1f} ms  aim {AIM * 1e3:.0f} ms  "
              f"ratio {med / AIM:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
