"""``aeset-serve``: the explorer of attainable equilibrium sets (viser).

    aeset-serve [--host 127.0.0.1] [--port 8080] [--data DIR] [--cache DIR] [--atlas FILE]
                [--cache-max-mb MB] [--max-computations N]

``Explorer`` owns the viser server, the section cache shared by all tabs and one
``Session`` per connected tab (``explorer.sessions[client_id]``).  On start it shows a
bundled section (``data/sections/<preset>.h5``) or computes the cheap default f16-sl
alpha x beta section (40 x 40, under a second; cached on disk after the first start).
What a browser sends is checked before viser acts on it (``wire.py``); at most
``max_computations`` sections or lines compute at once for all tabs (``slots.py``).
"""
from __future__ import annotations

import argparse
import collections
import logging
import sys
import threading
import time
import warnings
from pathlib import Path

import viser

from aeset.engine.aircraft import DATA_DIR
from aeset.engine.cache import SectionCache
from aeset.engine.compute import AxisSpec, SectionSpec
from aeset.engine.errors import AesetError
from aeset.engine.section import Section, SectionFileError
from aeset.engine.units import DEG

from . import viser_hints, wire
from .atlases import Atlases
from .session import Session
from .slots import DEFAULT_CONCURRENT, ComputeSlots

log = logging.getLogger("aeset.app")

SECTIONS_DIR = DATA_DIR / "sections"
ATLASES_DIR = DATA_DIR / "atlases"
DEFAULT_PRESETS = ("f16-fig6a", "f18-fig4a", "f14-fig8a")  # first bundled one found is shown on start
DEFAULT_SPEC = SectionSpec(
    aircraft="f16-sl", system="reduced", constraints=("alpha", "beta", "omega_v"),
    axes=(AxisSpec("alpha", -10 * DEG, 45 * DEG, 40), AxisSpec("beta", -20 * DEG, 20 * DEG, 40)),
    fixed=(("omega_v", 0.0),), altitude=5000.0, mach=0.4,
    title="F-16 (Stevens & Lewis tables): alpha x beta, Omega_V = 0, M 0.4, H 5 km")
MEMORY_SECTIONS = 16  # sections kept in memory (LRU) besides the disk cache


class Explorer:
    def __init__(self, *, host: str = "127.0.0.1", port: int = 8080, data_dirs=(), cache_dir=None,
                 sections_dir: Path | None = SECTIONS_DIR, atlases_dir: Path | None = ATLASES_DIR, atlas_files=(),
                 verbose: bool = False, jsbsim_dirs=(), cache_max_bytes: int | None = None,
                 max_computations: int = DEFAULT_CONCURRENT):
        self.data_dirs = tuple(Path(d) for d in data_dirs)
        self.cache = SectionCache(cache_dir, extra_dirs=self.data_dirs, max_bytes=cache_max_bytes,
                                  on_warning=lambda text: log.warning("%s", text))
        from aeset.engine.jsbsim.listing import offered

        # JSBSim models offered to every tab: the shipped ones aeset supports and those of
        # --jsbsim-dir; a tab can pick only from this list, never name a file itself.  Their
        # support status comes from the cache's listing (a model is built when a tab picks it)
        self.jsbsim_names = tuple(offered(tuple(Path(d) for d in jsbsim_dirs), cache_dir=self.cache.root))
        self.atlases = Atlases([atlases_dir], atlas_files)
        self.slots = ComputeSlots(max_computations)
        wire.install()  # a message that does not decode is one log line, not a closed connection
        _limit_arenas()  # before the tabs' threads start allocating
        self.sections_dir = Path(sections_dir) if sections_dir is not None else None
        self._memory: collections.OrderedDict = collections.OrderedDict()
        self._memory_lock = threading.Lock()
        self.sessions: dict[int, Session] = {}
        self._sessions_lock = threading.Lock()
        self._gone: set[int] = set()
        self._connecting: set[int] = set()
        self._trim_timer: threading.Timer | None = None
        self.default_section, self.default_source = self._default_section()
        viser_hints.install()  # handles share their props class's type hints (app/viser_hints.py)
        self.server = viser.ViserServer(host=host, port=port, label="aeset explorer", verbose=verbose)
        self.server.initial_camera.position = (5.0, -2.0, 11.0)  # see Session._aim_camera
        self.server.initial_camera.look_at = (5.0, 5.0, 0.0)
        self.server.initial_camera.up = (0.0, 0.0, 1.0)
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)

    @property
    def url(self) -> str:
        return f"http://{self.server.get_host()}:{self.server.get_port()}"

    # -- sections shared by all tabs ------------------------------------------------------
    def _default_section(self) -> tuple[Section, str]:
        for name in DEFAULT_PRESETS:
            sec = self.bundled(name)
            if sec is not None:
                return sec, f"bundled section {name}"
        sec, hit = self.cache.get_or_compute(DEFAULT_SPEC)
        self._remember(DEFAULT_SPEC, sec)
        return sec, "default section" + (" (cached)" if hit else "")

    def bundled(self, preset: str) -> Section | None:
        if self.sections_dir is None:
            return None
        path = self.sections_dir / f"{preset}.h5"
        if not path.is_file():
            return None
        key = ("bundled", str(path), path.stat().st_mtime)
        with self._memory_lock:
            if key in self._memory:
                self._memory.move_to_end(key)
                return self._memory[key]
        try:
            sec = Section.load(path)
        except SectionFileError as e:
            log.warning("ignoring bundled section: %s", e)
            return None
        self._remember(key, sec)
        return sec

    def _remember(self, key, sec: Section) -> None:
        with self._memory_lock:
            self._memory[key] = sec
            self._memory.move_to_end(key)
            while len(self._memory) > MEMORY_SECTIONS:
                self._memory.popitem(last=False)

    def lookup(self, spec: SectionSpec) -> Section | None:
        """A section already computed for this spec (memory, then disk cache), else None."""
        with self._memory_lock:
            if spec in self._memory:
                self._memory.move_to_end(spec)
                return self._memory[spec]
        sec = self.cache.get(spec)
        if sec is not None:
            self._remember(spec, sec)
        return sec

    def compute(self, spec: SectionSpec, progress, cancel, notify=None) -> Section:
        """The section for ``spec`` (cache, else computed when a slot is free; ``notify`` hears the
        place in the queue)."""
        sec, _ = self.limited(lambda: self.cache.get_or_compute(spec, progress=progress, cancel=cancel),
                              cancel, notify)
        self._remember(spec, sec)
        return sec

    def limited(self, work, cancel=None, notify=None):
        """``work()`` within the server's limit of concurrent computations."""
        return self.slots.run(work, cancel, notify)

    def cache_note(self) -> str:
        """Why the last result was not stored in the cache ('' when it was)."""
        return f" ({self.cache.write_problem})" if self.cache.write_problem else ""

    # -- tabs -----------------------------------------------------------------------------
    def _connect(self, client: viser.ClientHandle) -> None:
        """Build the tab's session and show the default section.  A tab that closes while
        this runs is dropped at the end (``_disconnect`` marks it gone): no session outlives
        its tab, whatever state it was in."""
        cid = client.client_id
        with self._sessions_lock:
            self._gone.discard(cid)
            self._connecting.add(cid)
        wire.guard_client(client, client.gui, lambda text: self._rejected(cid, text))
        session, built = None, False
        try:
            session = Session(self, client)
            session.show(self.default_section, self.default_source, sync_form=True)
            built = True
        except Exception as e:  # noqa: BLE001 - one tab's failure must not take the server down
            with self._sessions_lock:  # viser warns of messages queued "on a closed connection"
                closed = cid in self._gone or "closed connection" in str(e)
            if closed:  # the tab went while its panel was built: expected, one line
                log.info("tab %s closed while its panel was built (%s)", cid, type(e).__name__)
            else:
                log.exception("could not build the panel for client %s", cid)
        with self._sessions_lock:
            self._connecting.discard(cid)
            gone = cid in self._gone or not built
            self._gone.discard(cid)
            if not gone:
                self.sessions[cid] = session  # listed once its first section is shown
        if gone:
            if session is not None:
                session.close()
            self._release_soon()

    def _rejected(self, cid: int, text: str) -> None:
        """A message the tab sent was dropped (wire.py): say so in that tab."""
        s = self.sessions.get(cid)
        if s is not None:
            s.say(f"ignored: {text}", error=True)

    def _disconnect(self, client: viser.ClientHandle) -> None:
        with self._sessions_lock:
            s = self.sessions.pop(client.client_id, None)
            if s is None and client.client_id in self._connecting:
                self._gone.add(client.client_id)  # still connecting: _connect drops it
        if s is not None:
            s.close()
        self._release_soon()

    def _release_soon(self) -> None:
        """Give the memory of closed tabs back to the system, once things are quiet.

        A tab's objects are freed when it closes, but glibc keeps the freed pages in its
        per-thread arenas (viser's callback threads, the jobs'): 50 tabs opened and closed left
        RSS near 800 MB with no session alive.  ``malloc_trim`` returns them."""
        with self._sessions_lock:
            if self._trim_timer is not None:
                self._trim_timer.cancel()
            self._trim_timer = threading.Timer(1.0, _release_memory)
            self._trim_timer.daemon = True
            self._trim_timer.start()

    def wait_for_session(self, timeout: float = 10.0) -> Session:
        """The newest session, waiting for one to connect (tests, bench)."""
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            if self.sessions:
                return self.sessions[max(self.sessions)]
            time.sleep(0.02)
        raise TimeoutError("no client connected")

    def stop(self) -> None:
        for s in list(self.sessions.values()):
            s.close()
        self.server.stop()


MALLOC_ARENAS = 2


def _limit_arenas() -> None:
    """At most ``MALLOC_ARENAS`` glibc malloc arenas in this process.  Every thread that allocates
    (viser's callback threads, the tabs' jobs) otherwise gets an arena of its own, and freed
    memory stays scattered over them: 100 tabs opened and closed left RSS 80-190 MB above the
    start even after ``malloc_trim``; with two arenas it stayed within 15 MB (the threads hold
    the GIL while they allocate, so they hardly contend for an arena)."""
    import ctypes

    try:
        ctypes.CDLL("libc.so.6").mallopt(-8, MALLOC_ARENAS)  # M_ARENA_MAX
    except (OSError, AttributeError):  # not glibc
        pass


def _release_memory() -> None:
    import ctypes
    import gc

    gc.collect()
    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):  # not glibc: nothing to trim
        pass


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="aeset-serve", description="Explore attainable equilibrium sets in a browser.")
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=8080)
    ap.add_argument("--data", action="append", default=[], metavar="DIR", help="extra aircraft folder (repeatable)")
    ap.add_argument("--cache", default=None, metavar="DIR", help="section cache folder (default ~/.cache/aeset)")
    ap.add_argument("--atlas", action="append", default=[], metavar="FILE",
                    help="an atlas file (aeset atlas -o FILE) to offer in the Atlas folder (repeatable)")
    ap.add_argument("--jsbsim-dir", action="append", default=[], metavar="DIR",
                    help="folder of your own JSBSim models (DIR/*.xml, DIR/NAME/NAME.xml; repeatable)")
    ap.add_argument("--cache-max-mb", type=float, default=None, metavar="MB",
                    help="cache size cap; least recently used sections are removed beyond it (default 1024)")
    ap.add_argument("--max-computations", type=int, default=DEFAULT_CONCURRENT, metavar="N",
                    help=f"sections or lines computing at once for all tabs (default {DEFAULT_CONCURRENT})")
    ap.add_argument("--verbose", action="store_true", help="log viser connections")
    args = ap.parse_args(argv)
    if args.cache_max_mb is not None and not args.cache_max_mb > 0:
        print(f"aeset-serve: --cache-max-mb must be positive, got {args.cache_max_mb:g}", file=sys.stderr)
        return 2
    if not 1 <= args.max_computations <= 64:
        print(f"aeset-serve: --max-computations must be between 1 and 64, got {args.max_computations}",
              file=sys.stderr)
        return 2
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    warnings.showwarning = lambda message, *a, **k: log.warning("%s", message)  # one line each (a full cache)
    for flag, dirs in (("--data", args.data), ("--jsbsim-dir", args.jsbsim_dir)):
        for d in dirs:
            if not Path(d).is_dir():
                print(f"aeset-serve: {flag} {d}: no such folder", file=sys.stderr)
                return 2
    from aeset.engine.atlas import is_atlas_file

    for f in args.atlas:
        if not is_atlas_file(f):
            print(f"aeset-serve: --atlas {f}: not an atlas file", file=sys.stderr)
            return 2
    try:
        explorer = Explorer(host=args.host, port=args.port, data_dirs=args.data, cache_dir=args.cache,
                            atlas_files=args.atlas, verbose=args.verbose, jsbsim_dirs=args.jsbsim_dir,
                            max_computations=args.max_computations,
                            cache_max_bytes=None if args.cache_max_mb is None else int(args.cache_max_mb * 2**20))
    except (AesetError, OSError) as e:
        print(f"aeset-serve: {e}", file=sys.stderr)
        return 1
    print(f"aeset explorer: {explorer.url}  ({explorer.default_source})", flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        explorer.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
