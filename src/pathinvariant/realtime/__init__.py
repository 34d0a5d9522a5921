"""Driving a car in real time: ``pathinvariant drive`` and ``pathinvariant simcar``.

- :mod:`~pathinvariant.realtime.messages`: the wire formats (poses, commands, OSOYOO);
- :mod:`~pathinvariant.realtime.transport`: UDP sockets, a CSV pose replay, the inbox
  that keeps the newest good pose and counts the rest;
- :mod:`~pathinvariant.realtime.controller`: Algorithm 1 stepped on measured poses, with
  planning in a worker process;
- :mod:`~pathinvariant.realtime.loop`: the fixed-rate loop with its watchdog;
- :mod:`~pathinvariant.realtime.simcar`: a simulated car on the network.

The formats and the loop are described in docs/realtime.md.
"""

from pathinvariant.realtime.loop import DriveResult, DriveSettings, StartRefused, drive
from pathinvariant.realtime.messages import Command, CommandMode, OsoyooFormat, Pose
from pathinvariant.realtime.simcar import SimCarSettings, run_simcar

__all__ = ["drive", "DriveSettings", "DriveResult", "StartRefused", "Pose", "Command",
           "CommandMode", "OsoyooFormat", "SimCarSettings", "run_simcar"]
