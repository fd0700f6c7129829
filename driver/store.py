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

import contextlib
import hashlib
import json
import os
import socket
import sqlite3
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Iterator
from urllib.parse import quote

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
CREATE TABLE IF NOT EXISTS claims (
    hash      TEXT PRIMARY KEY,
    owner     TEXT NOT NULL,
    host      TEXT NOT NULL,
    pid       INTEGER NOT NULL,
    heartbeat REAL NOT NULL
);
"""

#: a claim whose owner has not renewed it for this long is stale (its sweep is gone): seconds
CLAIM_TTL = 300.0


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
    finished: float = 0.0   # time.time() when it was recorded


class Store:
    """A results store at ``path`` (created with its parent folder if missing, unless
    ``readonly``: then it must exist, and is only read, as ``status`` and ``report`` do).

    Every write is one transaction (BEGIN IMMEDIATE ... COMMIT), so concurrent writers (two
    sweeps, or a sweep and ``retry``) never interleave inside one; a damaged, empty or read-only
    file is refused with a message that says so."""

    def __init__(self, path: str | Path, readonly: bool = False):
        self.path = Path(path)
        self.readonly = readonly
        if self.path.exists() and self.path.is_file() and self.path.stat().st_size == 0:
            raise DriverError(f"{self.path}: an empty file (0 bytes), not a results store; remove it to start a "
                              f"new store there")
        if readonly and not self.path.exists():
            raise DriverError(f"{self.path}: no results store there")
        if not readonly:
            if self.path.exists() and not os.access(self.path, os.W_OK):
                raise DriverError(f"{self.path}: the results store is read-only; a sweep writes to it (make it "
                                  f"writable, or use another --store); `status` and `report` can read it")
            self.path.parent.mkdir(parents=True, exist_ok=True)
            if not self.path.exists():
                self._create()
        try:
            if readonly:
                # a read-only file (or folder) may lack the WAL's -shm: immutable then reads the file alone
                writable = os.access(self.path, os.W_OK) and os.access(self.path.parent, os.W_OK)
                uri = f"file:{quote(str(self.path.resolve()))}?mode=ro" + ("" if writable else "&immutable=1")
                self._db = sqlite3.connect(uri, uri=True, timeout=60, isolation_level=None)
            else:
                self._db = sqlite3.connect(self.path, timeout=60, isolation_level=None)
                self._db.execute("PRAGMA journal_mode=WAL")
                self._db.execute("PRAGMA synchronous=NORMAL")
            self._check_schema()
            check = self._db.execute("PRAGMA quick_check").fetchall()
        except sqlite3.DatabaseError as exc:
            raise DriverError(f"{self.path}: not a results store, or a damaged one ({exc})") from exc
        if check != [("ok",)]:
            raise DriverError(f"{self.path}: the results store is damaged ({'; '.join(r[0] for r in check[:3])}); "
                              f"`sqlite3 {self.path} .recover` may save its rows, or move it away and start afresh")

    def _create(self) -> None:
        """A new store appears whole: built under a temporary name, then linked into place (so that
        a second process never meets the 0-byte file SQLite starts with, and an existing store is
        never replaced)."""
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.new")
        try:
            db = sqlite3.connect(tmp, isolation_level=None)
            db.executescript(_SCHEMA)
            db.execute("INSERT INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))
            db.close()
            try:
                os.link(tmp, self.path)
            except FileExistsError:   # another process was first: use its store
                pass
        finally:
            tmp.unlink(missing_ok=True)

    @contextlib.contextmanager
    def _write(self) -> Iterator[sqlite3.Connection]:
        """One write transaction: BEGIN IMMEDIATE takes the write lock first, so that what it reads
        (an earlier row, a claim) stays true until it commits."""
        if self.readonly:
            raise DriverError(f"{self.path}: opened read-only")
        try:
            self._db.execute("BEGIN IMMEDIATE")
            try:
                yield self._db
            except BaseException:
                self._db.execute("ROLLBACK")
                raise
            self._db.execute("COMMIT")
        except sqlite3.DatabaseError as exc:
            raise DriverError(f"{self.path}: cannot write the results store ({exc})") from exc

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
        if self.readonly:
            if "jobs" not in tables:
                raise DriverError(f"{self.path}: not a results store (no jobs table)")
            return
        with self._write() as db:
            for statement in _SCHEMA.split(";"):
                if statement.strip():
                    db.execute(statement)
            db.execute("INSERT OR IGNORE INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))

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
        with self._write() as db:  # one transaction: the row is there completely or not at all
            old = db.execute("SELECT status, attempts, code FROM jobs WHERE hash=?", (h,)).fetchone()
            if old is not None and old[0] == "done" and old[2] == code:
                return h
            attempts = (old[1] + 1) if old and old[0] != "done" else 1
            db.execute(
                "INSERT OR REPLACE INTO jobs (hash, sweep, kind, seed, spec, status, reason, result, error,"
                " seconds, m2_version, code, attempts, finished) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                (h, sweep, spec.get("kind", ""), spec.get("seed"), canonical(spec), status, reason,
                 None if result is None else json.dumps(result, sort_keys=True), error, seconds,
                 m2_version, code, attempts, time.time()))
            db.execute("DELETE FROM claims WHERE hash=?", (h,))
        return h

    def reset_failed(self, sweep: str | None = None, hashes: Iterable[str] | None = None) -> int:
        """Forget failed and timed-out jobs (of ``sweep``, and among ``hashes`` if given) so that
        the next run retries them."""
        where, args = "status != 'done'", []
        if sweep is not None:
            where, args = where + " AND sweep = ?", [sweep]
        n = 0
        with self._write() as db:
            if hashes is None:
                return db.execute(f"DELETE FROM jobs WHERE {where}", args).rowcount
            hs = list(hashes)
            for i in range(0, len(hs), 500):
                chunk = hs[i:i + 500]
                n += db.execute(f"DELETE FROM jobs WHERE {where} AND hash IN ({','.join('?' * len(chunk))})",
                                      args + chunk).rowcount
        return n

    # -- claims: sweeps that share a store share its jobs -----------------------------------
    def claim(self, hashes: Iterable[str], owner: str, since: float | None = None) -> set[str]:
        """Claim for ``owner`` (one sweep) the jobs among ``hashes`` that no live sweep holds and, if
        ``since`` is given, that no sweep has recorded since then (a job another sweep finished
        after ours started is its, even though its claim is gone); return the ones that are now
        ``owner``'s.  Claims of a sweep that is gone (its process ended on this host, or it has not
        renewed them for CLAIM_TTL seconds) are dropped first."""
        now, host, pid = time.time(), socket.gethostname(), os.getpid()
        mine: set[str] = set()
        with self._write() as db:
            self._drop_stale(db, now)
            for h in hashes:
                row = db.execute("SELECT owner FROM claims WHERE hash=?", (h,)).fetchone()
                if row is None and since is not None and db.execute(
                        "SELECT 1 FROM jobs WHERE hash=? AND finished >= ?", (h, since)).fetchone():
                    continue
                if row is None:
                    db.execute("INSERT INTO claims VALUES (?,?,?,?,?)", (h, owner, host, pid, now))
                    mine.add(h)
                elif row[0] == owner:
                    mine.add(h)
        return mine

    def claimed_elsewhere(self, hashes: Iterable[str], owner: str) -> set[str]:
        """The jobs among ``hashes`` that a live sweep other than ``owner`` holds."""
        with self._write() as db:
            self._drop_stale(db, time.time())
            hs = list(hashes)
            out: set[str] = set()
            for i in range(0, len(hs), 500):
                chunk = hs[i:i + 500]
                out.update(r[0] for r in db.execute(
                    f"SELECT hash FROM claims WHERE owner != ? AND hash IN ({','.join('?' * len(chunk))})",
                    [owner] + chunk))
        return out

    def renew(self, owner: str) -> None:
        """Keep ``owner``'s claims alive (a sweep does every half minute)."""
        with self._write() as db:
            db.execute("UPDATE claims SET heartbeat=? WHERE owner=?", (time.time(), owner))

    def release(self, owner: str) -> None:
        with self._write() as db:
            db.execute("DELETE FROM claims WHERE owner=?", (owner,))

    @staticmethod
    def _drop_stale(db: sqlite3.Connection, now: float) -> None:
        here = socket.gethostname()
        for owner, host, pid, beat in db.execute(
                "SELECT owner, host, pid, MAX(heartbeat) FROM claims GROUP BY owner").fetchall():
            if (host == here and not _alive(pid)) or now - beat > CLAIM_TTL:
                db.execute("DELETE FROM claims WHERE owner=?", (owner,))

    # -- reading -----------------------------------------------------------------------------
    def _query(self, q: str, args: Iterable[Any] = ()) -> list[tuple]:
        try:
            return self._db.execute(q, list(args)).fetchall()
        except sqlite3.DatabaseError as exc:
            raise DriverError(f"{self.path}: cannot read the results store, it may be damaged ({exc}); "
                              f"`sqlite3 {self.path} .recover` may save its rows") from exc

    def done_hashes(self, hashes: Iterable[str], code: str | Iterable[str] | None = None) -> set[str]:
        """The jobs among ``hashes`` that are done (by code version ``code``, or by one of the
        versions ``code`` lists, if given)."""
        codes = None if code is None else ({code} if isinstance(code, str) else set(code))
        hs = list(hashes)
        found: set[str] = set()
        for i in range(0, len(hs), 500):
            chunk = hs[i:i + 500]
            q = f"SELECT hash, code FROM jobs WHERE status='done' AND hash IN ({','.join('?' * len(chunk))})"
            found.update(r[0] for r in self._query(q, chunk) if codes is None or r[1] in codes)
        return found

    def get(self, spec: dict[str, Any]) -> JobRecord | None:
        rows = self._query("SELECT * FROM jobs WHERE hash=?", (spec_hash(spec),))
        return self._record(rows[0]) if rows else None

    def records(self, sweep: str | None = None, status: str | None = None) -> Iterator[JobRecord]:
        q, args = "SELECT * FROM jobs WHERE 1=1", []
        if sweep is not None:
            q += " AND sweep=?"
            args.append(sweep)
        if status is not None:
            q += " AND status=?"
            args.append(status)
        for row in self._query(q + " ORDER BY sweep, kind, seed, hash", args):
            yield self._record(row)

    def summary(self) -> dict[str, dict[str, int]]:
        """sweep -> status -> count"""
        out: dict[str, dict[str, int]] = {}
        for sweep, status, count in self._query(
                "SELECT sweep, status, COUNT(*) FROM jobs GROUP BY sweep, status ORDER BY sweep"):
            out.setdefault(sweep, {})[status] = count
        return out

    @staticmethod
    def _record(row: tuple) -> JobRecord:
        (h, sweep, kind, seed, spec, status, reason, result, error, seconds, m2v, code, attempts, fin) = row
        return JobRecord(h, sweep, kind, seed, json.loads(spec), status, reason,
                         None if result is None else json.loads(result), error, seconds, m2v, code, attempts, fin)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
