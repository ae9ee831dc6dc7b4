"""Background work of one tab: its result applied in order under the tab's lock, or never.

``Jobs.start(what, work, apply)`` runs ``work(progress, cancel)`` in a worker thread.  When it
returns, ``apply(result)`` runs under the tab's lock, and only if the job is still the tab's
current one and was not cancelled.  ``cancel()`` (the user's Cancel, a newer choice that
supersedes the job, the tab closing) sets the job's event under the same lock, so
either the result was applied before (Cancel then leaves the status line saying what was shown) or it is
never applied, even when the work itself finished before it looked at the event.  Starting a
job stops the previous one, so only the newest can ever apply: results land in order.

The progress bar is hidden before ``apply`` draws (drawing a large section takes a while;
the bar must not linger over it).  The owner gives four callbacks: ``on_progress(fraction)``
(at most 10 a second), ``on_busy(busy, what)``, ``on_cancelled()`` (when the work gave up by itself) and
``on_error(message)`` (one line).
"""
from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass, field
from typing import Callable

from aeset.engine.compute import Cancelled
from aeset.engine.errors import AesetError

log = logging.getLogger("aeset.app")


@dataclass
class Job:
    what: str
    cancel: threading.Event = field(default_factory=threading.Event)
    thread: threading.Thread | None = None


class Jobs:
    def __init__(self, lock: threading.RLock, *, name: str, on_progress: Callable, on_busy: Callable,
                 on_cancelled: Callable, on_error: Callable):
        self.lock = lock
        self.name = name
        self.on_progress, self.on_busy = on_progress, on_busy
        self.on_cancelled, self.on_error = on_cancelled, on_error
        self.current: Job | None = None
        self._threads: list[threading.Thread] = []
        self.applied = 0  # results applied
        self.dropped = 0  # results that finished but were not applied (cancelled or superseded)

    @property
    def what(self) -> str:
        return self.current.what if self.current is not None else ""

    def busy(self) -> bool:
        """A job runs whose result may still be shown."""
        j = self.current
        return j is not None and j.thread is not None and j.thread.is_alive() and not j.cancel.is_set()

    def start(self, what: str, work: Callable, apply: Callable) -> None:
        with self.lock:
            self.stop()
            job = Job(what)
            last = [0.0]

            def progress(fraction, message=""):
                now = time.perf_counter()
                if self.current is job and not job.cancel.is_set() and (now - last[0] > 0.1 or fraction >= 1.0):
                    last[0] = now
                    self.on_progress(float(min(max(fraction, 0.0), 1.0)))

            def run():
                try:
                    result = work(progress, job.cancel)
                except Cancelled:
                    self._finish(job, None, cancelled=True)
                except AesetError as e:
                    self._finish(job, None, error=str(e).splitlines()[0] if str(e) else type(e).__name__)
                except Exception as e:  # noqa: BLE001 - a job's failure must not kill the tab
                    log.exception("error while %s", what)
                    self._finish(job, None, error=f"internal error while {what} ({type(e).__name__}); "
                                                  "see the server log")
                else:
                    self._finish(job, lambda: apply(result))

            job.thread = threading.Thread(target=run, name=f"aeset-job-{self.name}", daemon=True)
            self.current = job
            self._threads = [t for t in self._threads if t.is_alive()] + [job.thread]
            self.on_busy(True, what)
            job.thread.start()

    def _finish(self, job: Job, apply, *, cancelled: bool = False, error: str | None = None) -> None:
        with self.lock:
            if self.current is not job or job.cancel.is_set():  # cancelled or superseded: never shown
                if apply is not None:
                    self.dropped += 1
                return
            self.current = None
            self.on_busy(False, job.what)
            if error is not None:
                self.on_error(error)
                return
            if cancelled:  # the work gave up by itself
                self.on_cancelled()
                return
            try:
                apply()
                self.applied += 1
            except AesetError as e:
                self.on_error(str(e).splitlines()[0] if str(e) else type(e).__name__)
            except Exception as e:  # noqa: BLE001
                log.exception("error while showing the result of %s", job.what)
                self.on_error(f"internal error while showing {job.what} ({type(e).__name__}); see the server log")

    def cancel(self) -> bool:
        """Cancel the running job (the user's Cancel, a newer choice, the tab closing): True
        if one was running.  Its result will never be shown; progress and Cancel go at once."""
        with self.lock:
            j = self.current
            if j is None:
                return False
            j.cancel.set()
            self.current = None
            self.on_busy(False, j.what)
            return True

    stop = cancel

    def wait(self, timeout: float = 30.0) -> bool:
        """Block until every job of this tab has ended; True if they did (tests, bench)."""
        t0 = time.monotonic()
        with self.lock:  # start() lists a thread and starts it under the lock: never one not yet started
            threads = list(self._threads)
        for t in threads:
            t.join(max(0.0, timeout - (time.monotonic() - t0)))
        return not any(t.is_alive() for t in self._threads)


__all__ = ["Jobs", "Job"]
