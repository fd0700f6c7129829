"""Process groups on Linux: who is in one, killing all of it, parent-death signals, and exit
statuses (and out-of-memory messages) in words.  (The standard library has none of these; psutil would add a dependency for
two /proc reads.)

Every job process of the driver leads a session of its own (``start_new_session``), so that
it and everything it starts (M2, gfan) form one process group the driver can kill at once.
"""

from __future__ import annotations

import ctypes
import os
import signal
import time
from pathlib import Path

_PR_SET_PDEATHSIG = 1

#: what a process's stderr says when it ran out of memory (Python, M2's allocator, C++, the C library)
MEMORY_MARKERS = ("MemoryError", "out of memory", "Out of Memory", "std::bad_alloc", "Cannot allocate memory",
                  "cannot allocate memory", "mmap failed", "could not allocate",
                  "failed to map segment",   # the dynamic loader, under a small address-space limit
                  "Memory allocation still failed",   # OpenBLAS's buffers
                  "can't start new thread")   # a thread's stack, under an address-space limit


def looks_like_memory(text: str) -> bool:
    return any(m in text for m in MEMORY_MARKERS)


def group_members(pgid: int) -> list[int]:
    """The live processes (not zombies) of process group ``pgid``."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:  # ended meanwhile
            continue
        # "pid (comm) state ppid pgrp ...": comm may hold spaces and parentheses
        fields = stat[stat.rindex(")") + 2:].split()
        if fields[0] != "Z" and int(fields[2]) == pgid:
            out.append(int(entry.name))
    return out


def kill_group(pgid: int, keep: int | None = None, rounds: int = 50) -> None:
    """SIGKILL every process of group ``pgid`` but ``keep`` (a process that cleans up after its own
    group), again while any is left: a process may fork while the group is being killed."""
    for _ in range(rounds):
        left = [p for p in group_members(pgid) if p != keep]
        if not left:
            return
        for p in left:
            try:
                os.kill(p, signal.SIGKILL)
            except ProcessLookupError:
                pass
        time.sleep(0.01)


def set_parent_death_signal(sig: int = signal.SIGKILL) -> None:
    """Ask the kernel to send ``sig`` to this process when its parent (thread) ends (Linux
    prctl; a no-op elsewhere).  For the preexec_fn of a child."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, int(sig), 0, 0, 0)
    except (OSError, AttributeError):
        pass


def exit_text(returncode: int) -> str:
    """A process's exit status in words: "exited with status 3", "was killed by signal 9 (SIGKILL)"."""
    if returncode >= 0:
        return f"exited with status {returncode}"
    try:
        name = signal.Signals(-returncode).name
    except ValueError:
        return f"was killed by signal {-returncode}"
    return f"was killed by signal {-returncode} ({name})"
