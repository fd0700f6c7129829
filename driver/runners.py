"""The driver's side of the job processes (driver/runner.py): start one, send it a batch, wait
for the outcomes within the batch's time limit, and kill its whole process group (M2, gfan and
all) when the limit passes, when it crashes, or when the sweep stops.

:func:`run_batch` is what the executors run: a local pool (:class:`LocalExecutor`) keeps one job
process per slot across batches and replaces it after a timeout or a crash; a Dask worker starts
one per batch.  Either way a job never runs in the driver's or the Dask worker's own process,
so every job kind, M2 or Python, gets the same time and memory limits.
"""

from __future__ import annotations

import json
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import Executor, Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any, Callable

from .errors import DriverError
from .procs import exit_text, kill_group, looks_like_memory, set_parent_death_signal

PACKAGE_ROOT = Path(__file__).resolve().parent.parent

class RunnerStopped(Exception):
    """A job process ended before answering: ``reason`` (timeout, memory, crashed) and ``error``."""

    def __init__(self, reason: str, error: str) -> None:
        super().__init__(error)
        self.reason = reason
        self.error = error


def _preexec(memory_mb: int | None) -> Callable[[], None]:
    def apply() -> None:
        set_parent_death_signal(signal.SIGTERM)   # the runner then kills its group (runner.py)
        if memory_mb is not None:
            import resource
            limit = int(memory_mb) * 1024 * 1024
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    return apply


class Runner:
    """One job process (``python3 -m driver.runner``), the leader of its own process group, with
    its own temporary folder (its cwd and TMPDIR; removed when it ends), ``memory_mb`` its
    address-space limit (inherited by M2)."""

    def __init__(self, memory_mb: int | None = None) -> None:
        self.memory_mb = memory_mb
        self.tmp = tempfile.mkdtemp(prefix="avdriver-")
        self._err_path = Path(self.tmp) / "runner.err"
        env = dict(os.environ)
        env["AVDRIVER_RUNNER_TMP"] = env["TMPDIR"] = self.tmp
        env.pop("AVDRIVER_MEMORY_MB", None)
        if memory_mb is not None:
            env["AVDRIVER_MEMORY_MB"] = str(memory_mb)
        env.setdefault("OPENBLAS_NUM_THREADS", "1")   # one core per job: the pool gives the parallelism
        # the job process imports this checkout's driver, whatever is installed
        env["PYTHONPATH"] = os.pathsep.join([str(PACKAGE_ROOT)] + [p for p in [env.get("PYTHONPATH")] if p])
        with open(self._err_path, "wb") as err:
            self.proc = subprocess.Popen([sys.executable, "-m", "driver.runner", str(os.getpid())],
                                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=err, cwd=self.tmp,
                                         env=env, start_new_session=True, preexec_fn=_preexec(memory_mb))
        self._buffer = b""

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stderr_tail(self, lines: int = 30) -> str:
        try:
            text = self._err_path.read_text(errors="replace")
        except OSError:
            return ""
        return "\n".join(text.strip().splitlines()[-lines:])

    def _line(self, deadline: float) -> bytes | None:
        """The next protocol line, or None at EOF; raises TimeoutError at the deadline."""
        fd = self.proc.stdout.fileno()
        while b"\n" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError
            ready, _, _ = select.select([fd], [], [], left)
            if not ready:
                continue
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                return None
            self._buffer += chunk
        line, self._buffer = self._buffer.split(b"\n", 1)
        return line

    def run(self, specs: list[dict[str, Any]], timeout: float) -> list[dict[str, Any]]:
        """Send a batch and collect its messages.  Raises RunnerStopped (and kills the process)
        when the time limit passes or the process ends without finishing the batch; the messages
        received until then are in the exception's ``messages``."""
        deadline = time.monotonic() + timeout
        messages: list[dict[str, Any]] = []
        try:
            self.proc.stdin.write((json.dumps({"specs": specs}) + "\n").encode())
            self.proc.stdin.flush()
            while True:
                line = self._line(deadline)
                if line is None:
                    break
                message = json.loads(line)
                if message.get("end"):
                    return messages
                messages.append(message)
        except TimeoutError:
            self.kill()
            stop = RunnerStopped("timeout", f"timed out after {timeout:g} s")
        except (BrokenPipeError, OSError, ValueError) as exc:   # died before reading, or a torn line
            stop = self._death(f"({type(exc).__name__}: {exc})")
        else:
            stop = self._death("")
        stop.messages = messages  # type: ignore[attr-defined]
        raise stop

    def _death(self, extra: str) -> RunnerStopped:
        """Why the process ended (read before its folder goes), then kill what is left."""
        kill_group(self.proc.pid)
        code = self.proc.wait()
        tail = self.stderr_tail()
        self.kill()
        limit = f" (limit {self.memory_mb} MB)" if self.memory_mb is not None else ""
        # under an address-space limit a failed exec or stack growth is a SIGKILL without a word
        if looks_like_memory(tail) or (self.memory_mb is not None and code == -signal.SIGKILL):
            return RunnerStopped("memory", f"the job process ran out of memory{limit}, {exit_text(code)}:\n{tail}")
        hint = " (the system's out-of-memory killer, or a kill -9)" if code == -signal.SIGKILL else ""
        return RunnerStopped("crashed", f"the job process {exit_text(code)}{hint} {extra}".rstrip() + f":\n{tail}")

    def terminate(self) -> None:
        """Kill the process and its whole group (safe from any thread: the thread waiting for its
        answers then sees it end, and cleans up)."""
        kill_group(self.proc.pid)

    def kill(self) -> None:
        """Kill the process and its whole group; remove the temporary folder."""
        kill_group(self.proc.pid)
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:  # pragma: no cover - SIGKILL was sent
            pass
        for f in (self.proc.stdin, self.proc.stdout):
            try:
                f.close()
            except OSError:
                pass
        shutil.rmtree(self.tmp, ignore_errors=True)

    def close(self) -> None:
        """End the process: EOF on its stdin (it kills what is left of its group), then kill."""
        if self.alive():
            try:
                self.proc.stdin.close()
                self.proc.wait(timeout=5)
            except (OSError, subprocess.TimeoutExpired):
                pass
        self.kill()


class Slot:
    """A place for one job process, reused across batches (a local pool's thread holds one)."""

    def __init__(self) -> None:
        self.runner: Runner | None = None
        self._lock = threading.Lock()
        self.closed = False

    def get(self, memory_mb: int | None) -> Runner:
        with self._lock:
            if self.closed:
                raise RunnerStopped("crashed", "the sweep is stopping")
            if self.runner is not None and (not self.runner.alive() or self.runner.memory_mb != memory_mb):
                self.runner.close()
                self.runner = None
            if self.runner is None:
                self.runner = Runner(memory_mb)
            return self.runner

    def close(self) -> None:
        with self._lock:
            self.closed = True
            if self.runner is not None:
                self.runner.close()
                self.runner = None

    def discard(self) -> None:
        """By the slot's own thread: kill its job process group at once and clean up."""
        with self._lock:
            self.closed = True
            runner, self.runner = self.runner, None
        if runner is not None:
            runner.kill()

    def kill(self) -> None:
        """From another thread (Ctrl-C): kill the job process group, refuse further batches."""
        with self._lock:
            self.closed = True
            runner = self.runner
        if runner is not None:
            runner.terminate()


class LocalExecutor(Executor):
    """The local pool: ``workers`` threads, each with a :class:`Slot` for its job process.  No pool
    worker process exists, so none can outlive the driver; ``submit(fn, *args)`` calls
    ``fn(*args, runner=slot)``.  ``kill()`` stops every job process at once (Ctrl-C)."""

    def __init__(self, workers: int) -> None:
        if workers < 1:
            raise DriverError(f"--workers must be at least 1, got {workers}")
        self.workers = workers
        self._threads = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="avdriver-slot")
        self._slots: dict[int, Slot] = {}
        self._lock = threading.Lock()

    def _slot(self) -> Slot:
        with self._lock:
            return self._slots.setdefault(threading.get_ident(), Slot())

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        return self._threads.submit(lambda: fn(*args, runner=self._slot(), **kwargs))

    def kill(self) -> None:
        with self._lock:
            slots = list(self._slots.values())
        for s in slots:
            s.kill()

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._threads.shutdown(wait=wait, cancel_futures=cancel_futures)
        with self._lock:
            slots = list(self._slots.values())
        for s in slots:
            s.close()
