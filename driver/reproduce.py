"""`avdriver reproduce`: run a paper's sweeps into the store, compare with tables/paper/, write
tables/reproduced/.  What each sweep computes lives in driver/papers/."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from . import REPO_ROOT
from .errors import DriverError
from .executors import make_executor
from .m2run import gfan_executable, m2_executable
from .paperdata import PAPER_DIR, load_notes, load_table
from .papers import Spec, Sweep, paper_sweeps, sweep_name
from .profiles import get_profile, seed_ranges
from .provenance import code_group, code_version, current_codes, provenance
from .report import BAD, MISSING, OK, compare, write_table_report
from .selection import select_jobs
from .store import JobRecord, Store, canonical
from .sweep import SweepStats, run_sweep

DEFAULT_STORE = REPO_ROOT / "results" / "store.sqlite"


def sweep_jobs(sweep: Sweep, profile: str, only: tuple[str, ...] = ()) -> list[Spec]:
    """The jobs of one sweep, restricted by ``only`` (see :func:`driver.selection.select_jobs`)."""
    get_profile(profile)
    return select_jobs(sweep.jobs(profile), only, sweep_name(sweep, profile))


def paper_jobs(paper: str, profile: str, only: tuple[str, ...] = (), part: str | None = None) -> list[Spec]:
    """The jobs of a paper's sweeps (or of its sweep ``part``)."""
    return [s for sw in paper_sweeps(paper, part) for s in sweep_jobs(sw, profile, only)]


def result_reader(store: Store):
    """spec -> its record if it holds a result of the current code (of the files its kind's group
    depends on, provenance.CODE_GROUPS), else None."""
    codes = current_codes()

    def result_of(spec: Spec) -> JobRecord | None:
        rec = store.get(spec)
        ok = rec is not None and rec.status == "done" and rec.code in codes[code_group(spec["kind"])]
        return rec if ok else None
    return result_of


def assemble(sweep: Sweep, specs: list[Spec], store: Store) -> tuple[dict[str, Any], list[int]]:
    """The computed results of a sweep, from the store, in the layout the paper tables refer to.
    Jobs without a result of the current code are left out (their cells read "not computed")."""
    return sweep.assemble(specs, result_reader(store))


def run(paper: str, profile_name: str, *, part: str | None = None, store_path: Path = DEFAULT_STORE,
        scheduler: str | None = None, workers: int | None = None, batch_size: int = 10,
        timeout: float = 3600.0, memory_mb: int | None = None, progress: bool = True,
        only: tuple[str, ...] = (), log=print) -> SweepStats:
    """Run (or resume) a paper's sweeps into the store (only the jobs ``only`` selects, if given)."""
    sweeps = paper_sweeps(paper, part)
    jobs = {sw.name: sweep_jobs(sw, profile_name, only) for sw in sweeps}
    if any(sw.needs_m2 and jobs[sw.name] for sw in sweeps):
        m2_executable()  # a missing M2 is a clear error before any job starts
    if any(s.get("options", {}).get("remark5_ugb") or s["kind"] in ("dv_tropical", "dv_tropical_degree", "dv_theorem44")
           for specs in jobs.values() for s in specs):
        gfan_executable()  # likewise gfan, which Remark 5's and the tropical jobs run
    total = SweepStats()
    with Store(store_path) as store, make_executor(scheduler, workers) as ex:
        for sw in sweeps:
            name = sweep_name(sw, profile_name)
            specs = jobs[sw.name]
            log(f"[{paper}] sweep {name}: {len(specs)} jobs" + (f" (--only {' '.join(only)})" if only else "")
                + f", store {store_path}" + (f", Dask scheduler {scheduler}" if scheduler else ""))
            t0 = time.monotonic()
            stats = run_sweep(store, name, specs, ex, batch_size=batch_size, timeout=timeout,
                              memory_mb=memory_mb, progress=progress, label=name)
            log(f"[{paper}] {stats.line()} ({time.monotonic() - t0:.0f} s)")
            total = total + stats
    return total


def report(paper: str, profile_name: str, out_dir: Path, command: str, *, part: str | None = None,
           store_path: Path = DEFAULT_STORE, only: tuple[str, ...] = (), log=print) -> dict[str, dict[str, int]]:
    """Compare what the store holds for a paper's sweeps with tables/paper/ and write the reports
    (from the jobs ``only`` selects, if given: the other rows read "not computed")."""
    profile = get_profile(profile_name)
    if not Path(store_path).exists():
        raise DriverError(f"no results store at {store_path}; run `avdriver run --paper {paper}` first")
    summary: dict[str, dict[str, int]] = {}
    for sw in paper_sweeps(paper, part):
        summary.update(report_sweep(sw, profile.name, out_dir, command, store_path=store_path, only=only, log=log))
    return summary


def report_sweep(sw: Sweep, profile: str, out_dir: Path, command: str, *, store_path: Path,
                 only: tuple[str, ...] = (), log=print) -> dict[str, dict[str, int]]:
    specs = sweep_jobs(sw, profile, only)
    selected = {canonical(s) for s in specs}
    with Store(store_path, readonly=True) as store:
        computed, seeds = assemble(sw, specs, store)
        failed = [r for r in store.records(sweep_name(sw, profile))
                  if r.status != "done" and canonical(r.spec) in selected]
    out_dir.mkdir(parents=True, exist_ok=True)
    prov = provenance(profile, seeds, command)
    prov["m2_script" if sw.needs_m2 else "job"] = sw.computed_by
    prov["store"] = str(store_path)
    # the hash of the files this sweep's jobs depend on (provenance.CODE_GROUPS; "code_version"
    # above covers every file): a later change elsewhere leaves these results current
    prov["code_version_of_jobs"] = code_version(sw.name)
    prov["jobs"] = {"total": len(specs), "failed": len(failed)}
    if only:
        prov["only"] = list(only)
    if computed.get("m2_version"):
        prov["m2_version_of_results"] = computed["m2_version"]
    (out_dir / f"{sw.name}-computed.json").write_text(json.dumps({"provenance": prov, "computed": computed},
                                                                 indent=1, sort_keys=True))
    notes = load_notes(sw.paper)
    command_for = sw.recompute(specs) if sw.recompute is not None else None
    summary: dict[str, dict[str, int]] = {}
    for stem, prefix in sw.tables:
        table = load_table(PAPER_DIR / f"{stem}.json", prefix)
        verdicts = compare(table, computed, notes)
        summary[stem] = write_table_report(out_dir, stem, table, verdicts, notes, prov, command_for)
        c = summary[stem]
        log(f"[{sw.paper}] {stem}: {c[OK]} {OK}  {c[BAD]} {BAD}  {c[MISSING]} not computed")
    if sw.sections is not None:
        with Store(store_path, readonly=True) as store:
            sw.sections(out_dir, computed, prov, specs, result_reader(store))
    write_summary(out_dir, sw.name, summary, prov, failed)
    return summary


def reproduce(paper: str, profile_name: str, out_dir: Path, timeout: float, command: str, *,
              part: str | None = None, store_path: Path = DEFAULT_STORE, scheduler: str | None = None,
              workers: int | None = None, batch_size: int = 10, memory_mb: int | None = None,
              progress: bool = True, only: tuple[str, ...] = (), log=print) -> dict[str, dict[str, int]]:
    """run + report."""
    paper_sweeps(paper, part)
    get_profile(profile_name)
    run(paper, profile_name, part=part, store_path=store_path, scheduler=scheduler, workers=workers,
        batch_size=batch_size, timeout=timeout, memory_mb=memory_mb, progress=progress, only=only, log=log)
    return report(paper, profile_name, out_dir, command, part=part, store_path=store_path, only=only, log=log)


def write_summary(out_dir: Path, paper: str, summary: dict[str, dict[str, int]], prov: dict[str, Any],
                  failed: list | None = None) -> None:
    path = out_dir / "README.md"
    rows = {}
    if path.exists():  # keep the other papers' lines
        for line in path.read_text().splitlines():
            if line.startswith("| [") and "](" in line:
                rows[line.split("]")[0][3:]] = line
    for stem, c in summary.items():
        profile = prov["profile"] + (f" (--only {' '.join(prov['only'])})" if prov.get("only") else "")
        rows[stem] = f"| [{stem}]({stem}.md) | {c[OK]} | {c[BAD]} | {c[MISSING]} | {profile} | {prov['date']} |"
    text = ["# Reproduced tables", "",
            "Written by `make reproduce-tables` (`avdriver reproduce`). Every number is computed by the",
            "packages; the papers' numbers in `tables/paper/` are only compared against. A ✗ is a",
            "disagreement, explained under Findings in its table's page with an M2 session to rerun.", "",
            "| table | ✓ | ✗ | not computed | profile | date |", "|---|---|---|---|---|---|"]
    text += [rows[k] for k in sorted(rows)]
    text += ["", f"Last run ({paper}): commit `{prov['git_commit']}`, Macaulay2 {prov['m2_version']}, "
             f"{prov['gfan_version']}, seeds {seed_ranges(prov['seeds'])}. Each table page has its own provenance.", ""]
    parts = sorted(d.name for d in out_dir.iterdir() if d.is_dir() and (d / "README.md").exists())
    if parts:
        text += ["Reports of parts of a profile (`avdriver reproduce --only ...`), each in a folder of its own:", ""]
        text += [f"- [{d}]({d}/README.md)" for d in parts] + [""]
    if failed:
        text += [f"Jobs of the {paper} sweep that failed ({len(failed)}; their cells read \"not computed\"; "
                 "`avdriver status` lists them, `avdriver retry` reruns them):", ""]
        text += [f"- `{canonical(r.spec)}`: {r.status} ({r.reason})" for r in failed] + [""]
    path.write_text("\n".join(text))
