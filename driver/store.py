"""The results store: one SQLite file (WAL mode), one row per job.

A job is identified by the hash of its spec (canonical JSON).  A row is written
once, in one transaction, when the job ends (done / failed / timeout), so a
driver killed at any moment leaves only whole rows: re-running the sweep skips
the finished jobs and runs the rest.  Failed jobs can be reset and retried.

Each row also records the code version (a hash of the files its job's kind depends on:
the M2 package and job scripts of its paper, or the solver; see
:data:`driver.provenance.CODE_GROUPS`): a result computed by other code does not count
as done, and is replaced when the job runs again.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Iterator

from .errors import DriverError

#: bump when the table layout changes; an older or newer store is refused
SCHEMA_VERSION = 2

STATUSES = ("done", "failed", "timeout")

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS jobs (
    hash      TEXT PRIMARY KEY,
    sweep     TEXT NOT NULL,
    kind      TEXT NOT NULL,
    seed      INTEGER,
    spec      TEXT NOT NULL,
    status    TEXT NOT NULL CHECK (status IN ('done', 'failed', 'timeout')),
    reason    TEXT,
    result    TEXT,
    error     TEXT,
    seconds   REAL,
    m2_version TEXT,
    code      TEXT,
    attempts  INTEGER NOT NULL DEFAULT 1,
    finished  REAL NOT NULL
);
CREATE INDEX IF NOT EXISTS jobs_sweep ON jobs (sweep, status);
"""


def canonical(spec: dict[str, Any]) -> str:
    return json.dumps(spec, sort_keys=True, separators=(",", ":"))


def spec_hash(spec: dict[str, Any]) -> str:
    """The job's identity: SHA-256 of its canonical JSON (key order does not matter)."""
    return hashlib.sha256(canonical(spec).encode()).hexdigest()[:20]


@dataclass(frozen=True)
class JobRecord:
    hash: str
    sweep: str
    kind: str
    seed: int | None
    spec: dict[str, Any]
    status: str
    reason: str | None
    result: Any
    error: str | None
    seconds: float | None
    m2_version: str | None
    code: str | None
    attempts: int


class Store:
    """A results store at ``path`` (created with its parent folder if missing)."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self._db = sqlite3.connect(self.path, timeout=60, isolation_level=None)
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=NORMAL")
            self._check_schema()
        except sqlite3.DatabaseError as exc:
            raise DriverError(f"{self.path}: not a results store ({exc})") from exc

    def _check_schema(self) -> None:
        tables = {r[0] for r in self._db.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        if "meta" in tables:
            row = self._db.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()
            found = int(row[0]) if row else None
            if found != SCHEMA_VERSION:
                raise DriverError(f"{self.path}: results store has schema version {found}, this driver "
                                  f"needs {SCHEMA_VERSION}; use another --store file or remove this one")
        elif tables:
            raise DriverError(f"{self.path}: an SQLite file that is not a results store (tables {sorted(tables)})")
        with self._db:
            self._db.executescript(_SCHEMA)
            self._db.execute("INSERT OR IGNORE INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- writing -----------------------------------------------------------------------------
    def record(self, sweep: str, spec: dict[str, Any], status: str, *, result: Any = None,
               reason: str | None = None, error: str | None = None, seconds: float | None = None,
               m2_version: str | None = None, code: str | None = None) -> str:
        """Write the outcome of one job (replacing an earlier failed attempt, or a done one of
        other code; never a done one of the same code)."""
        if status not in STATUSES:
            raise DriverError(f"unknown job status {status!r}; expected one of {STATUSES}")
        h = spec_hash(spec)
        with self._db:  # one transaction: the row is there completely or not at all
            old = self._db.execute("SELECT status, attempts, code FROM jobs WHERE hash=?", (h,)).fetchone()
            if old is not None and old[0] == "done" and old[2] == code:
                return h
            attempts = (old[1] + 1) if old and old[0] != "done" else 1
            self._db.execute(
                "INSERT OR REPLACE INTO jobs (hash, sweep, kind, seed, spec, status, reason, result, error,"
                " seconds, m2_version, code, attempts, finished) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                (h, sweep, spec.get("kind", ""), spec.get("seed"), canonical(spec), status, reason,
                 None if result is None else json.dumps(result, sort_keys=True), error, seconds,
                 m2_version, code, attempts, time.time()))
        return h

    def reset_failed(self, sweep: str | None = None, hashes: Iterable[str] | None = None) -> int:
        """Forget failed and timed-out jobs (of ``sweep``, and among ``hashes`` if given) so that
        the next run retries them."""
        where, args = "status != 'done'", []
        if sweep is not None:
            where, args = where + " AND sweep = ?", [sweep]
        n = 0
        with self._db:
            if hashes is None:
                return self._db.execute(f"DELETE FROM jobs WHERE {where}", args).rowcount
            hs = list(hashes)
            for i in range(0, len(hs), 500):
                chunk = hs[i:i + 500]
                n += self._db.execute(f"DELETE FROM jobs WHERE {where} AND hash IN ({','.join('?' * len(chunk))})",
                                      args + chunk).rowcount
        return n

    # -- reading -----------------------------------------------------------------------------
    def done_hashes(self, hashes: Iterable[str], code: str | Iterable[str] | None = None) -> set[str]:
        """The jobs among ``hashes`` that are done (by code version ``code``, or by one of the
        versions ``code`` lists, if given)."""
        codes = None if code is None else ({code} if isinstance(code, str) else set(code))
        hs = list(hashes)
        found: set[str] = set()
        for i in range(0, len(hs), 500):
            chunk = hs[i:i + 500]
            q = f"SELECT hash, code FROM jobs WHERE status='done' AND hash IN ({','.join('?' * len(chunk))})"
            found.update(r[0] for r in self._db.execute(q, chunk) if codes is None or r[1] in codes)
        return found

    def get(self, spec: dict[str, Any]) -> JobRecord | None:
        row = self._db.execute("SELECT * FROM jobs WHERE hash=?", (spec_hash(spec),)).fetchone()
        return None if row is None else self._record(row)

    def records(self, sweep: str | None = None, status: str | None = None) -> Iterator[JobRecord]:
        q, args = "SELECT * FROM jobs WHERE 1=1", []
        if sweep is not None:
            q += " AND sweep=?"
            args.append(sweep)
        if status is not None:
            q += " AND status=?"
            args.append(status)
        for row in self._db.execute(q + " ORDER BY sweep, kind, seed, hash", args):
            yield self._record(row)

    def summary(self) -> dict[str, dict[str, int]]:
        """sweep -> status -> count"""
        out: dict[str, dict[str, int]] = {}
        for sweep, status, count in self._db.execute(
                "SELECT sweep, status, COUNT(*) FROM jobs GROUP BY sweep, status ORDER BY sweep"):
            out.setdefault(sweep, {})[status] = count
        return out

    @staticmethod
    def _record(row: tuple) -> JobRecord:
        (h, sweep, kind, seed, spec, status, reason, result, error, seconds, m2v, code, attempts, _fin) = row
        return JobRecord(h, sweep, kind, seed, json.loads(spec), status, reason,
                         None if result is None else json.loads(result), error, seconds, m2v, code, attempts)
