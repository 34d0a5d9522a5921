"""The loops' clock: waiting for a deadline on the monotonic clock, and SIGINT/SIGTERM
as a flag that a loop polls (so that it can send a stop command before it exits)."""

from __future__ import annotations

import signal
import threading

__all__ = ["wait_until", "StopSignals"]


def wait_until(target: float, spin: float, clock, sleep) -> None:
    """Return at ``clock() >= target``: sleep until ``spin`` seconds before it, then
    busy-wait (a sleep overshoots by 0.1 ms or more; the spin does not)."""
    remaining = target - clock()
    if remaining > spin:
        sleep(remaining - spin)
    while clock() < target:
        pass


class StopSignals:
    """While the block runs, SIGINT and SIGTERM set ``received`` (the signal's name)
    instead of raising; outside the main thread it only holds ``received = None``."""

    def __init__(self):
        self.received = None
        self.previous = {}

    def __enter__(self) -> StopSignals:
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self.previous[sig] = signal.signal(sig, self._handle)
        return self

    def _handle(self, signum, frame) -> None:
        self.received = signal.Signals(signum).name

    def __exit__(self, *exc) -> bool:
        for sig, handler in self.previous.items():
            signal.signal(sig, handler)
        return False
