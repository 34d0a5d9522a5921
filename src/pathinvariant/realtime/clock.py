"""The loops' clock: waiting for a deadline on the monotonic clock, and SIGINT/SIGTERM
as a flag that a loop polls (so that it can send a stop command before it exits)."""

from __future__ import annotations

import contextlib
import os
import signal
import threading

__all__ = ["wait_until", "StopSignals", "realtime_priority", "check_priority"]


def check_priority(priority, name: str = "priority") -> None:
    """None, or a SCHED_FIFO priority 1..99 (ValueError naming ``name`` otherwise)."""
    if priority is not None and (isinstance(priority, bool) or not isinstance(priority, int)
                                 or not 1 <= priority <= 99):
        raise ValueError(f"{name} = {priority!r}: expected None or an integer in [1, 99]")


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


@contextlib.contextmanager
def realtime_priority(priority: int | None, option: str = "--priority"):
    """Run the block under Linux's SCHED_FIFO at ``priority`` (1..99; None: unchanged),
    then restore the previous policy. Other processes of the machine then cannot
    preempt the loop between ticks; it needs root or CAP_SYS_NICE (OSError otherwise).
    Start helper processes (the planning worker) before: they keep the normal policy."""
    if priority is None:
        yield
        return
    if not hasattr(os, "sched_setscheduler"):
        raise OSError(f"{option} {priority}: SCHED_FIFO is not available on this system")
    check_priority(priority, option)
    policy, param = os.sched_getscheduler(0), os.sched_getparam(0)
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except OSError as exc:
        raise OSError(f"{option} {priority}: cannot use SCHED_FIFO ({exc.strerror}): run "
                      "as root or with CAP_SYS_NICE, or leave the option out") from None
    try:
        yield
    finally:
        os.sched_setscheduler(0, policy, param)
