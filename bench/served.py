"""What the explorer benchmarks share: a real in-process Explorer on a free port with one real
websocket client (app/wsclient.py, the browser's protocol) whose first section has arrived, and
the quiet-wait and percentile helpers.

    from served import serving, settle, percentiles   # bench/ is on the path when a bench runs
"""
from __future__ import annotations

import contextlib
import socket
import statistics
import tempfile
import time

from aeset.app.serve import Explorer
from aeset.app.wsclient import ViserClient


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def settle(client, quiet: float = 0.2, timeout: float = 30.0) -> None:
    """Wait until no message has reached ``client`` for ``quiet`` seconds (at most ``timeout``)."""
    t0 = time.monotonic()
    last = -1
    while client.count() != last and time.monotonic() - t0 < timeout:
        last = client.count()
        time.sleep(quiet)


def percentiles(xs, *qs: float) -> list[float]:
    """The median and the given upper percentiles (nearest rank) of ``xs``."""
    xs = sorted(xs)
    return [statistics.median(xs)] + [xs[min(len(xs) - 1, int(q * len(xs)))] for q in qs]


@contextlib.contextmanager
def serving(quiet: float = 0.3, **explorer_args):
    """(explorer, client, session): a server with a fresh cache, one tab connected and settled;
    the client closed and the server stopped on leaving."""
    with tempfile.TemporaryDirectory() as cache:
        ex = Explorer(port=free_port(), cache_dir=cache, **explorer_args)
        client = ViserClient(ex.url)
        try:
            s = ex.wait_for_session()
            client.wait_for(lambda m: m["type"] == "LabelMessage")
            settle(client, quiet)
            yield ex, client, s
        finally:
            client.close()
            time.sleep(0.3)
            ex.stop()
