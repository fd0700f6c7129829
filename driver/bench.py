"""`avdriver bench`: the packages' strategies against plain elimination, as ratios."""

from __future__ import annotations

from .errors import DriverError
from .m2run import run_script

SCRIPTS = {"dv": "dv_bench.m2", "rm": "rm_bench.m2"}

#: (n, prime or 0 for QQ, run the plain-elimination baseline); plain elimination for n = 4
#: takes over an hour (the paper), so it is not part of the default benchmark
RM_CASES = [[2, 32003, True], [2, 0, True], [3, 32003, True], [3, 0, True], [4, 32003, False]]


def _ms(us: int) -> str:
    return f"{us / 1000:9.1f}"


def bench(paper: str, repeats: int = 3, timeout: float = 3600.0, log=print) -> dict:
    if paper == "driver":
        return bench_driver(log)
    if paper == "solver":
        return bench_solver(log)
    if paper == "interp":
        return bench_interp(timeout, log)
    if paper == "minimal":
        return bench_minimal(log)
    if paper == "tropical":
        return bench_tropical(timeout, log)
    if paper not in SCRIPTS:
        raise DriverError(f"unknown paper {paper!r}; expected one of {', '.join(SCRIPTS)}, driver, solver, minimal, "
                          "interp or tropical")
    if repeats < 1:
        raise DriverError("--repeats must be at least 1")
    if paper == "rm":
        return bench_rm(timeout, log)
    log(f"[{paper}] benchmarking with M2, minimum of {repeats} runs per timing ...")
    res = run_script(SCRIPTS[paper], {"repeats": repeats}, timeout=timeout)
    log(f"Macaulay2 {res['m2_version']}; times in ms (CPU), ratio = elimination / ours (> 1: ours is faster)")
    header = (f"{'row':28} {'Thm3.2':>9} {'elim+deg':>9} {'ratio':>6}   {'ideal':>9} {'elim':>9} {'ratio':>6}")
    log(header)
    log("-" * len(header))
    for r in res["rows"]:
        d_ratio = r["us_degree_eliminate"] / max(r["us_degree_theorem32"], 1)
        i_ratio = r["us_ideal_eliminate"] / max(r["us_ideal_fast"], 1)
        log(f"{r['descriptor']:28} {_ms(r['us_degree_theorem32'])} {_ms(r['us_degree_eliminate'])} {d_ratio:6.2f}"
            f"   {_ms(r['us_ideal_fast'])} {_ms(r['us_ideal_eliminate'])} {i_ratio:6.2f}")
    return res


def bench_rm(timeout: float, log=print) -> dict:
    log("[rm] rigidMultiviewIdeal: two-stage (default) vs one-stage in the normal form vs plain elimination, "
        "seed 1 cameras ...")
    res = run_script(SCRIPTS["rm"], {"cases": RM_CASES}, timeout=timeout)
    log(f"Macaulay2 {res['m2_version']}; CPU seconds; ratios = other / two-stage (> 1: two-stage is faster); "
        "default/norm. = the default call (original image coordinates) over the normalized one")
    log(f"{'n':>2} {'field':>9} {'gens':>5} {'2-stage':>9} {'1-stage':>9} {'ratio':>6} {'triples':>9} "
        f"{'ratio':>6} {'map back':>9} {'default/norm.':>13} {'plain':>9} {'ratio':>7}")
    for r in res["rows"]:
        plain = r.get("ms_eliminate")
        back = r.get("ms_map_back")
        one = r["ms_one_stage"]
        trip = r.get("ms_triples")
        t_ratio = "-" if trip is None else f"{trip / max(r['ms_sparse'], 1):.2f}"
        ratio = f"{plain / max(r['ms_sparse'], 1):7.1f}" if plain is not None else "      -"
        default = "-" if back is None else f"{(r['ms_sparse'] + back) / max(r['ms_sparse'], 1):.1f}"
        log(f"{r['n']:>2} {r['field']:>9} {r['gens']:>5} {r['ms_sparse'] / 1000:9.2f} {one / 1000:9.2f} "
            f"{one / max(r['ms_sparse'], 1):6.1f} {'-' if trip is None else f'{trip / 1000:.2f}':>9} "
            f"{t_ratio:>6} "
            f"{'-' if back is None else f'{back / 1000:.2f}':>9} "
            f"{default:>13} "
            f"{'-' if plain is None else f'{plain / 1000:.2f}':>9} {ratio}"
            + ("" if r.get("one_stage_equal", True) else "  (one-stage result differs!)")
            + ("" if r.get("triples_equal", True) else "  (Triples result differs!)"))
    return res


def bench_tropical(timeout: float, log=print) -> dict:
    """Table 4: each model's tropical variety through gfan, with and without its coordinate
    symmetries, in the same run (wall seconds of the job, M2 start-up included)."""
    import time

    from .jobs import run_batch
    log("[tropical] Table 4 rows: tropicalFan from the parametrization's starting cone, gfan _tropicaltraverse "
        f"with --symmetry vs without (timeout {timeout:g} s each) ...")
    log(f"{'model':>5} {'symmetries':>10} {'with':>9} {'without':>9} {'ratio':>6}  f-vector")
    rows = []
    for model in ("F", "E", "G", "G'"):
        row: dict = {"model": model}
        for sym in (True, False):
            t0 = time.monotonic()
            out = run_batch([{"kind": "dv_tropical", "model": model, "symmetry": sym, "seed": 0}], timeout=timeout)[0]
            key = "with" if sym else "without"
            row[key] = time.monotonic() - t0 if out["status"] == "done" else None
            if out["status"] == "done":
                row.setdefault("f_vector", out["result"]["f_vector"])
                if sym:
                    row["symmetries"] = out["result"]["symmetries"]
                elif out["result"]["f_vector"] != row["f_vector"]:
                    row["mismatch"] = True
            else:
                row[key + "_status"] = out["status"]
        w, wo = row.get("with"), row.get("without")
        log(f"{model:>5} {row.get('symmetries', '-'):>10} {'-' if w is None else f'{w:.1f}':>9} "
            f"{'-' if wo is None else f'{wo:.1f}':>9} {'-' if not (w and wo) else f'{wo / w:.1f}':>6}  "
            f"{row.get('f_vector')}" + ("  (fans differ!)" if row.get("mismatch") else "")
            + ("" if wo is not None else f"  (without symmetry: {row.get('without_status')})"))
        rows.append(row)
    return {"rows": rows}


def bench_driver(log=print, seeds: int = 4) -> dict:
    """Driver overhead and sweep throughput: M2 start-up per job, batching, local pool vs Dask."""
    import statistics
    import tempfile
    import time
    from pathlib import Path

    import os

    from .executors import make_executor
    from .jobs import TEST_KINDS_VARIABLE, run_batch
    from .store import Store
    from .sweep import run_sweep

    os.environ[TEST_KINDS_VARIABLE] = "1"  # the trivial M2 job is the test kind "probe" (driver/testing.py)
    out: dict = {}
    t = []
    for k in range(3):
        t0 = time.monotonic()
        [o] = run_batch([{"kind": "probe", "behaviour": "ok", "seed": k}])
        t.append(time.monotonic() - t0)
    out["overhead_s"] = statistics.median(t)
    log(f"[driver] one trivial M2 job (start-up, JSON in and out): {out['overhead_s']:.2f} s")
    t0 = time.monotonic()
    run_batch([{"kind": "probe", "behaviour": "ok", "seed": k} for k in range(20)])
    out["overhead_batched_s"] = (time.monotonic() - t0) / 20
    log(f"[driver] the same, 20 jobs in one batch: {out['overhead_batched_s']:.3f} s per job")

    specs = [{"kind": "rm", "n": 2, "seed": s, "field": 32003} for s in range(1, seeds + 1)]
    dv = [{"kind": "dv", "seeds": [1], "eliminate": False, "tables": ["table1"]}]

    def sweep(label: str, jobs: list, batch: int, scheduler: str | None = None) -> float:
        with tempfile.TemporaryDirectory() as tmp, Store(Path(tmp) / "b.sqlite") as st, \
                make_executor(scheduler, 2) as ex:
            t0 = time.monotonic()
            stats = run_sweep(st, "bench", jobs, ex, batch_size=batch, progress=False)
            dt = time.monotonic() - t0
        rate = len(jobs) / dt
        log(f"[driver] {label:44} {dt:7.1f} s  {rate * 60:7.2f} jobs/min  ({stats.failed} failed)")
        return rate

    out["rm2_local_batch1"] = sweep(f"RM n = 2, {seeds} seeds, local pool, batch 1", specs, 1)
    out["rm2_local_batch"] = sweep(f"RM n = 2, {seeds} seeds, local pool, batch {seeds // 2}", specs, seeds // 2)
    out["dv_table1_local"] = sweep("DV Table 1 (one job), local pool", dv, 1)
    try:
        from distributed import LocalCluster
    except ImportError:  # pragma: no cover
        log("[driver] Dask not installed; skipping the cluster comparison")
        return out
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        out["rm2_dask_batch"] = sweep(f"RM n = 2, {seeds} seeds, Dask (2 workers), batch {seeds // 2}",
                                      specs, seeds // 2, cluster.scheduler_address)
        out["dv_table1_dask"] = sweep("DV Table 1 (one job), Dask", dv, 1, cluster.scheduler_address)
    log(f"[driver] ratio Dask / local pool (RM n = 2 throughput): {out['rm2_dask_batch'] / out['rm2_local_batch']:.2f}")
    return out


def bench_solver(log=print, batch: int = 2000, seed: int = 1, sweep_scenes: int = 40000, rounds: int = 3) -> dict:
    """The f+E+λ solver: µs per instance (batched) in one chart, for the compiled kernel ("c") and
    the numpy code, against numpy's batched solve of a 103x103 system with 23 right-hand sides plus
    eig of a 23x23 matrix (in chunks of the solver's size) measured in the same run: the three are
    timed in turns on blocks of 250 instances, ``rounds`` times over the batch, so that a machine
    whose speed drifts slows all three alike.  Then the full solver (retries in further charts,
    real-root extraction), its accuracy on Section 5.2's noise-free scenes (median log10
    relative error of λ and f, best real root; instances without a root within 1e-6; instances
    left unstable), and the scenes per second of a fel sweep on 2 cores (local pool), with the
    time that makes for a 500,000-scene scenario.  Run with one BLAS thread
    (OPENBLAS_NUM_THREADS=1) for per-core figures."""
    import tempfile
    import time
    from pathlib import Path

    import numpy as np

    from .executors import make_executor
    from .felnumpy import CHUNK
    from .minimal import _kernel, solve_batch, solve_chart
    from .scenes import paper_scenes
    from .store import Store
    from .sweep import run_sweep

    xf, xd, truth = paper_scenes(batch, seed)
    rng = np.random.default_rng(0)
    A = rng.normal(size=(batch, 103, 103)); B = rng.normal(size=(batch, 103, 23)); M = rng.normal(size=(batch, 23, 23))

    def baseline(sl: slice) -> None:
        for i in range(sl.start, sl.stop, CHUNK):
            np.linalg.solve(A[i:min(i + CHUNK, sl.stop)], B[i:min(i + CHUNK, sl.stop)])
            np.linalg.eig(M[i:min(i + CHUNK, sl.stop)])
    backends = ["c", "numpy"] if _kernel("auto") is not None else ["numpy"]
    if backends == ["numpy"]:
        log("[solver] the C kernel cannot be built here (no C compiler or numpy's LAPACK not found): numpy only")
    runs = {"baseline": baseline}
    for b in backends:
        runs[b] = lambda sl, b=b: solve_chart(xf[sl], xd[sl], None, None, backend=b)
    for f in runs.values():
        f(slice(0, 8))
    total = dict.fromkeys(runs, 0.0)
    for _ in range(rounds):
        for i in range(0, batch, 250):
            sl = slice(i, min(i + 250, batch))
            for name, f in runs.items():
                t0 = time.perf_counter()
                f(sl)
                total[name] += time.perf_counter() - t0
    us = {name: t / (rounds * batch) * 1e6 for name, t in total.items()}
    t_base = us["baseline"]
    t0 = time.perf_counter()
    full = solve_batch(xf, xd)
    t_full = (time.perf_counter() - t0) / batch
    lam_err = np.array([min((abs(q["lam"] - l) / abs(l) for q in sols), default=np.inf)
                        for sols, l in zip(full["solutions"], truth["lam"])])
    f_err = np.array([min((abs(q["f"] - f) / f for q in sols if np.isfinite(q["f"])), default=np.inf)
                      for sols, f in zip(full["solutions"], truth["f"])])
    with np.errstate(divide="ignore"):
        med_lam, med_f = float(np.median(np.log10(lam_err))), float(np.median(np.log10(f_err)))
    main = backends[0]
    res = {"backend": main, "us_solver_one_chart": us[main], "us_solver_full": t_full * 1e6, "us_baseline": t_base,
           "ratio": us[main] / t_base, "median_log10_err_lam": med_lam, "median_log10_err_f": med_f,
           "failed": int(full["failed"].sum()), "unstable": float(np.mean(full["unstable"])),
           "no_close_root": float(np.mean(lam_err > 1e-6))}
    for b in backends:
        res[f"us_one_chart_{b}"], res[f"ratio_{b}"] = us[b], us[b] / t_base
    log(f"[solver] {batch} instances, one chart, µs per instance: "
        + ", ".join(f"{b} {us[b]:.0f} (ratio {us[b] / t_base:.2f})" for b in backends)
        + f"; baseline solve 103x103 (23 right-hand sides) + eig 23x23 {t_base:.0f}")
    log(f"[solver] with the retries in other charts and real-root extraction ({main}): "
        f"{res['us_solver_full']:.0f} µs per instance")
    log(f"[solver] median log10 relative error of λ {med_lam:.2f}, of f {med_f:.2f}; instances without a "
        f"root within 1e-6: {100 * res['no_close_root']:.2f}%; unstable after all charts "
        f"{100 * res['unstable']:.2f}%; flagged {res['failed']}")
    jobs = 8
    specs = [{"kind": "fel", "scenario": "noise-free", "seed": 1000 + j, "count": sweep_scenes // jobs}
             for j in range(jobs)]
    with tempfile.TemporaryDirectory() as tmp, Store(Path(tmp) / "b.sqlite") as st, make_executor(None, 2) as ex:
        t0 = time.monotonic()
        stats = run_sweep(st, "bench", specs, ex, batch_size=1, progress=False)
        wall = time.monotonic() - t0
    res["scenes_per_second_2_cores"] = sweep_scenes / wall
    log(f"[solver] fel sweep, {sweep_scenes} noise-free scenes in {jobs} jobs on 2 cores: {wall:.1f} s, "
        f"{res['scenes_per_second_2_cores']:.0f} scenes/s, so 500,000 scenes take "
        f"{500000 / res['scenes_per_second_2_cores'] / 60:.1f} min ({stats.failed} failed)")
    return res


def bench_minimal(log=print, budget: float = 3e6) -> dict:
    """The minimal solvers of Tables 1-2 (driver.solvers): µs per instance of each against the numpy
    floor of its template size (a batched LU of the square block with |R| right-hand sides and
    the |B| x |B| eig), timed in turns on blocks of the same instances (an mp job: seed 1000,
    about ``budget`` / (rows x columns) scenes, between 20 and 500; 2 for a template of more than
    LARGE_COLUMNS columns).  Run with one BLAS thread."""
    from .mpjobs import run_mp_job
    from .papers.mp import LARGE_COLUMNS, solver_rows
    from .solvers import load_solver
    out = {}
    log(f"[minimal] {'problem':22} {'strategy':9} {'template':>12} {'scenes':>6} {'µs':>9} {'floor µs':>9} {'ratio':>6}")
    for d, st in solver_rows():
        rows, cols = load_solver(d, strategy=st).shape
        n = 2 if cols > LARGE_COLUMNS else int(max(20, min(500, budget / (rows * cols))))
        r = run_mp_job({"kind": "mp", "problem": d, "strategy": st, "seed": 1000, "count": n})
        ratio = r["us_per_instance"] / r["us_floor"]
        out[f"{d}/{st}"] = {"us": r["us_per_instance"], "us_floor": r["us_floor"], "ratio": ratio, "scenes": n}
        log(f"[minimal] {d:22} {st:9} {f'{rows} x {cols}':>12} {n:6d} {r['us_per_instance']:9.0f} "
            f"{r['us_floor']:9.0f} {ratio:6.2f}")
    out["f+E+lambda in turns"] = fel_in_turns(log, [st for d, st in solver_rows() if d == "f+E+lambda"])
    return out


def fel_in_turns(log=print, strategies: list[str] | None = None, rounds: int = 3, scenes: int = 500) -> dict:
    """The issue's measure of an f+E+λ solver: its time against Section 5's solver's in the same
    run, here in turns on the same scenes (the rows of bench_minimal are minutes apart, and a
    shared machine's speed drifts by more than their differences), the least of ``rounds``."""
    from .mpjobs import run_mp_job
    strategies = strategies or ["paper", "pencil"]
    times: dict[str, list[float]] = {st: [] for st in strategies}
    for _ in range(rounds):
        for st in strategies:
            r = run_mp_job({"kind": "mp", "problem": "f+E+lambda", "strategy": st, "seed": 1001, "count": scenes})
            times[st].append(r["us_per_instance"])
    best = {st: min(v) for st, v in times.items()}
    out = {st: {"us": best[st], "vs_paper": best[st] / best["paper"] if "paper" in best else None}
           for st in strategies}
    log(f"[minimal] f+E+lambda in turns ({rounds} rounds of {scenes} scenes, the least): "
        + ", ".join(f"{st} {best[st]:.0f} µs" + (f" ({best[st] / best['paper']:.2f})" if "paper" in best else "")
                    for st in strategies))
    return out


def bench_interp(timeout: float = 3600.0, log=print, workers_total: int = 7) -> dict:
    """Interpolation (driver/interp.py) against elimination on the same cameras: Table 2's row
    for n = 3 and 4 in total degree <= 8 (one process, CPU time) against rigidMultiviewIdeal's
    two-stage elimination of the whole ideal; and the class jobs of four cameras (total degree
    <= ``workers_total``) swept through the local pool with 1 and with 2 workers; and one job per
    class against one job per total degree (``rm_classes``) for 3 and 4 cameras in total degree 8."""
    import tempfile
    import time
    from pathlib import Path

    from .executors import make_executor
    from .interpjobs import _table2, class_specs
    from .store import Store
    from .sweep import run_sweep

    log("[interp] elimination (two-stage, normalized coordinates, ZZ/32003, seed 1) ...")
    res = run_script(SCRIPTS["rm"], {"cases": [[3, 32003, False], [4, 32003, False]], "one_stage": False, "map_back": False,
                                     "triples": False},
                     timeout=timeout)
    out: dict = {"m2_version": res["m2_version"], "rows": []}
    log(f"{'n':>2} {'elimination s':>14} {'interpolation s':>16} {'ratio':>6} {'gens (elim / interp <= 8)':>27}")
    for r in res["rows"]:
        t0 = time.process_time()
        row = _table2(32003, 1, r["n"], 8)
        t_interp = time.process_time() - t0
        ratio = r["ms_sparse"] / 1000 / max(t_interp, 1e-9)
        out["rows"].append({"n": r["n"], "s_elimination": r["ms_sparse"] / 1000, "s_interpolation": t_interp,
                            "ratio": ratio, "gens_elimination": r["gens"], "gens_interpolation": row["num_gens"]})
        log(f"{r['n']:>2} {r['ms_sparse'] / 1000:14.1f} {t_interp:16.1f} {ratio:6.2f} "
            f"{str(r['gens']) + ' / ' + str(row['num_gens']):>27}")
    specs = [s for s in class_specs(4, 1, 32003, range(2, workers_total + 1)) if s["n"] == 4]
    walls = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as tmp, Store(Path(tmp) / "b.sqlite") as st, \
                make_executor(None, workers) as ex:
            t0 = time.monotonic()
            stats = run_sweep(st, "bench", specs, ex, batch_size=1, progress=False)
            walls[workers] = time.monotonic() - t0
        log(f"[interp] {len(specs)} class jobs (4 cameras, total degree <= {workers_total}), {workers} worker(s): "
            f"{walls[workers]:.1f} s ({stats.failed} failed)")
    out["speedup_2_over_1"] = walls[1] / walls[2]
    log(f"[interp] speed-up of 2 workers over 1: {out['speedup_2_over_1']:.2f}")
    # one job per class (each eliminates the pieces just below its class) against one job for all
    # classes of a total degree (the leading-monomial check, sharing every piece below)
    from .interpjobs import grouped_class_specs, run_class_job, run_classes_job
    for k, total in ((3, 8), (4, 8)):
        t0 = time.process_time()
        single = [run_class_job(s) for s in class_specs(k, 1, 32003, [total]) if s["n"] == k]
        t_single = time.process_time() - t0
        t0 = time.process_time()
        group = run_classes_job(grouped_class_specs(k, 1, 32003, [total])[0])
        t_group = time.process_time() - t0
        same = [r["count"] for r in single] == [r["count"] for r in group["classes"]]
        out.setdefault("grouped", []).append({"n": k, "total": total, "s_class_jobs": t_single, "s_grouped": t_group,
                                              "ratio": t_single / max(t_group, 1e-9), "same_counts": same})
        log(f"[interp] {k} cameras, total degree {total}: {len(single)} class jobs {t_single:.1f} s, one grouped "
            f"job {t_group:.1f} s (ratio {t_single / max(t_group, 1e-9):.2f}; {group['certified']} classes "
            f"settled by the check; counts {'agree' if same else 'DIFFER'})")
    return out
