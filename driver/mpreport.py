"""The report of the minimal-solver sweep: tables/reproduced/dv-minimal-solvers.md."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .paperdata import PAPER_DIR

LITERATURE = PAPER_DIR.parent / "literature" / "dv-minimal-templates.json"
REPORT = "dv-minimal-solvers"


def aggregate(results: list[dict[str, Any]]) -> dict[str, Any]:
    """The jobs of one solver summed: counts, histograms, the median of each log10 error (bins of
    0.1: the bin where half the instances are reached; 99 stands for no real solution) and the
    median over jobs of the µs per instance and of its ratio to the floor."""
    n = sum(r["count"] for r in results)
    first = results[0]
    out: dict[str, Any] = {k: first[k] for k in ("problem", "strategy", "shape", "basis", "points", "degree")}
    out["runtime"] = "/".join(sorted({r["runtime"] for r in results if "runtime" in r}))
    out["basis_selection"] = "/".join(sorted({r.get("basis_selection", "standard") for r in results}))
    out.update(n=n, jobs=len(results), missed=sum(r["missed"] for r in results),
               failed=sum(r["failed"] for r in results), unstable=sum(r["unstable"] for r in results),
               fallback=sum(r.get("fallback", 0) for r in results), fallback_strategy=first.get("fallback_strategy"))
    real: dict[int, int] = {}
    for r in results:
        for k, c in r["real_roots"].items():
            real[int(k)] = real.get(int(k), 0) + c
    out["real_roots"] = dict(sorted(real.items()))
    med = {}
    for key in first["log10_err"]:
        hist: dict[float, int] = {}
        for r in results:
            for b, c in r["log10_err"][key].items():
                hist[float(b)] = hist.get(float(b), 0) + c
        seen = 0
        for b in sorted(hist):
            seen += hist[b]
            if 2 * seen >= n:
                med[key] = b
                break
    out["median_log10_err"] = med
    us = sorted(r["us_per_instance"] for r in results)
    ratios = sorted(r["us_per_instance"] / r["us_floor"] for r in results)
    out["us_per_instance"] = us[len(us) // 2]
    out["ratio_to_floor"] = ratios[len(ratios) // 2]
    out["us_floor"] = sorted(r["us_floor"] for r in results)[len(results) // 2]
    return out


def _size(t: list[int] | None) -> str:
    return "none found" if not t else f"{t[0]} × {t[1]}"


def _public(row: dict[str, Any], solutions: int | None = None) -> str:
    """The smallest public template (with its spurious eigenvalues, where its eigenvalue problem is
    larger than the problem's ``solutions``), and the public standard-basis one where it is larger."""
    best, std, eig = row.get("template"), row.get("standard"), row.get("eigenvalues")
    spurious = f", {eig} eigenvalues: {eig - solutions} spurious" if best and eig and solutions and eig > solutions else ""
    return _size(best) + spurious + (f" (std {_size(std)})" if std and std != best else "")


#: two miss counts differ when a two-sided binomial test of their split rejects equal rates at this level
MISS_TEST_LEVEL = 0.05
#: a default within this share of the fastest solver's time stays (the sweeps' times vary by 5-10 %
#: between runs on a shared machine: f+E+λ's paper solver 317 and 336 µs in two full sweeps)
TIME_TOLERANCE = 0.10


def measured_best(rows: dict[str, dict[str, Any]], problem: str, default: str | None = None) -> str | None:
    """The strategy that measured best on ``problem`` (our rule for driver.solvers.DEFAULT_STRATEGY):
    of the solvers whose misses are not significantly more than the fewest (binomial test at
    MISS_TEST_LEVEL on the two counts, equal scene counts), ``default`` where it is one of them
    within TIME_TOLERANCE of the fastest's time, else the fastest; None when no solver of it ran."""
    from scipy.stats import binomtest
    mine = {k.split("/")[1]: r for k, r in rows.items() if k.split("/")[0] == problem}
    if not mine:
        return None
    fewest = min(r["missed"] / r["n"] for r in mine.values())

    def as_good(r: dict[str, Any]) -> bool:
        a, b = round(fewest * r["n"]), r["missed"]
        return b <= a or binomtest(a, a + b, 0.5).pvalue >= MISS_TEST_LEVEL
    good = {st: r["us_per_instance"] for st, r in mine.items() if as_good(r)}
    fastest = min(good, key=good.get)
    if default in good and good[default] <= (1 + TIME_TOLERANCE) * good[fastest]:
        return default
    return fastest


def defaults_section(rows: dict[str, dict[str, Any]]) -> list[str]:
    """Each problem's default strategy against the one :func:`measured_best` picks from this sweep."""
    from .solvers import DEFAULT_STRATEGY, DESCRIPTORS
    lines = ["## Default solvers", "",
             "`load_solver(problem)` runs `driver.solvers.DEFAULT_STRATEGY`'s strategy (else the null-space "
             "template). Our rule for it, applied to this table: of the problem's solvers whose misses are not "
             f"significantly more than the fewest (two-sided binomial test at {MISS_TEST_LEVEL:g} on the two "
             f"counts), the default where its time is within {100 * TIME_TOLERANCE:g} % of the fastest's (the "
             "sweeps' times vary by that much between runs), else the fastest.", "",
             "| problem | default | measured best | |", "|---|---|---|---|"]
    for d in DESCRIPTORS:
        default = DEFAULT_STRATEGY.get(d, "template")
        best = measured_best(rows, d, default)
        if best is None:
            continue
        lines.append(f"| {d} | {default} | {best} | {'✓' if best == default else '✗'} |")
    return lines + [""]


#: issue 23's targets: a solver that finds the truth in this share of the noise-free scenes, and
#: f+E+λ's: at most this many template columns with the 23 x 23 action matrix, this time against
#: Section 5's solver's in the same run (100 µs where it takes ~250), median log10 error of λ and
#: share of misses at most these
FOUND_TARGET = 0.99
FEL_COLUMNS, FEL_TIME_RATIO, FEL_LOG10_LAM, FEL_MISSED = 50, 0.4, -10.0, 0.005


def _no_larger(ours: list[int], theirs: list[int] | None) -> str:
    """Our reading of "no larger (rows x columns)": rows and columns each at most the public one's."""
    if not theirs:
        return "—"
    return "✓" if ours[0] <= theirs[0] and ours[1] <= theirs[1] else "✗"


def targets_section(rows: dict[str, dict[str, Any]], lit: dict[str, Any],
                    scenarios: dict[str, dict[str, Any]] | None = None) -> list[str]:
    """Issue 23's targets against this sweep: per problem the best share found and our smallest
    template against the public one; f+E+λ's template, time and stability."""
    from .solvers import DESCRIPTORS
    lines = ["## The issue's targets", "",
             f"Issue 23: every problem with a solver that finds the truth in ≥ {100 * FOUND_TARGET:g} % of the "
             "noise-free scenes (the best of its solvers here), and a template no larger than the smallest public "
             "one (our reading: rows and columns each at most its; — where none is public).", "",
             "| problem | found (best solver) | ≥ 99 % | our smallest template | public | no larger |", "|---|---|---|---|---|---|"]
    for d in DESCRIPTORS:
        mine = {k.split("/")[1]: r for k, r in rows.items() if k.split("/")[0] == d}
        if not mine:
            lines.append(f"| {d} | no solver | ✗ | | {_size(lit.get(d, {}).get('template'))} | |")
            continue
        st, best = min(mine.items(), key=lambda kv: kv[1]["missed"] / kv[1]["n"])
        found = 1 - best["missed"] / best["n"]
        small = min(mine.values(), key=lambda r: (r["shape"][0] * r["shape"][1], r["shape"]))["shape"]
        public = lit.get(d, {}).get("template")
        lines.append(f"| {d} | {100 * found:.2f} % ({st}, {best['n']} scenes) | {'✓' if found >= FOUND_TARGET else '✗'} "
                     f"| {small[0]} × {small[1]} | {_size(public)} | {_no_larger(small, public)} |")
    lines.append("")
    fel = {k.split("/")[1]: r for k, r in rows.items() if k.split("/")[0] == "f+E+lambda"}
    paper = fel.get("paper")
    if paper:
        lines += [f"f+E+λ (the issue: a template of ≤ {FEL_COLUMNS} columns with the 23 × 23 action matrix, "
                  f"≤ {FEL_TIME_RATIO:g} times Section 5's solver's time in the same run, median log10 error of λ "
                  f"≤ {FEL_LOG10_LAM:g}, misses ≤ {100 * FEL_MISSED:g} %):", "",
                  "| strategy | template | columns, action | time against paper (mp rows) | log10 err λ | missed |",
                  "|---|---|---|---|---|---|"]
        for st, r in fel.items():
            if st == "paper":
                continue
            ratio = r["us_per_instance"] / paper["us_per_instance"]
            lam = r["median_log10_err"].get("lam", 99)
            cols = r["shape"][1] <= FEL_COLUMNS and r["basis"] == r["degree"]
            lines.append(f"| {st} | {r['shape'][0]} × {r['shape'][1]}, \\|B\\| {r['basis']} | {'✓' if cols else '✗'} "
                         f"| {ratio:.2f} {'✓' if ratio <= FEL_TIME_RATIO else '✗'} | {lam:g} {'✓' if lam <= FEL_LOG10_LAM else '✗'} "
                         f"| {100 * r['missed'] / r['n']:.2f} % {'✓' if r['missed'] <= FEL_MISSED * r['n'] else '✗'} |")
        if scenarios:
            ratios = [scenarios[f"{sc}/pencil"]["us_per_instance"] / scenarios[f"{sc}/paper"]["us_per_instance"]
                      for sc in ("noise-free", "noise", "sideways")
                      if f"{sc}/pencil" in scenarios and f"{sc}/paper" in scenarios]
            if ratios:
                lo, hi = f"{min(ratios):.2f}", f"{max(ratios):.2f}"
                lines += ["", f"On Tables 5–10's scenes (jobs of 1000 scenes, one call each; the mp rows time blocks "
                          f"of 100) the pencil solver takes {lo if lo == hi else lo + '–' + hi} times Section 5's "
                          f"solver's time {'✓' if max(ratios) <= FEL_TIME_RATIO else '✗'}."]
        lines.append("")
    return lines


def write_mp_report(out_dir: Path, computed: dict[str, Any], prov: dict[str, Any]) -> Path:
    from .solvers import DESCRIPTORS
    from .solvers.pivoted import PIVOTED_COLUMNS
    from .solvers.template import SUFFIX
    lit = json.loads(LITERATURE.read_text())["rows"]
    paper = {r["key"]: r["cells"] for t in ("dv-table1.json", "dv-table2.json")
             for r in json.loads((PAPER_DIR / t).read_text())["rows"]}
    rows = {key: aggregate(v) for key, v in computed.get("solvers", {}).items() if v}
    from .papers.mp import solver_rows
    wanted = {f"{p}/{st}" for p, st in solver_rows()}
    lines = [f"# Minimal solvers of Distortion Varieties, Tables 1–2", "",
             "Written by `make reproduce-tables` (`avdriver reproduce --paper dv --sweep minimal`): every "
             "minimal problem of Tables 1–2 solved by `driver.solvers` on noise-free random scenes "
             "(`driver/solvers/scenes.py`: Section 5.2's geometry; f uniform in [0.5, 2.5] on the sides that "
             "carry it, each λ uniform in [−0.7, 0] — our choice for the problems other than f+E+λ). "
             "Points and solutions are those of the exported template, computed by M2, checked against "
             "Tables 1–2 (✓). Templates: ours (rows × columns, |B| = size of the action matrix) against the "
             "smallest public one we know of (with the number of its eigenvalues where some are spurious: a redundant "
             "solving set, the solutions filtered afterwards) and, in brackets, the public one in a standard monomial basis "
             "(`tables/literature/`, not from the paper; the public solvers use the action of 1/z, z an unknown). Strategy: template = the null-space formulation, "
             "reduced = the reduced formulation (`Formulation => \"Reduced\"`), greedy = the same with the basis chosen "
             "by greedy row removal (`BasisSelection => \"Greedy\"`), pencil = the pencil formulation (`Formulation => "
             "\"Pencil\"`: the reduced system's relation λ c(z) + d(z) = 0 parametrized by its lines z = z* + s v(λ), "
             "unknowns s and λ, no spurious solutions) with the greedy basis, paper = Section 5's solver; in brackets the "
             "runtime: c = compiled (`driver/solvers/kernel.c` for the reduced and pencil formulations, `driver/fel_kernel.c` "
             "for the paper's), numpy = `driver.solvers.numeric` / `reduced`; pivoted basis: the action "
             "matrix's basis chosen per instance by column-pivoted QR among the permissible monomials "
             "(`driver.solvers.pivoted`, Byröd et al. 2009; the runtime's default for null-space templates of more "
             f"than {PIVOTED_COLUMNS} columns), else the template's standard monomials; \"x % to template\" "
             "(or paper): the share of the scenes that the solver left unstable or singular and that the problem's "
             "null-space solver (Section 5's for f+E+λ) solved again, its answer counted (`load_solver(..., "
             "fallback=\"auto\")`, the default). Time: µs per "
             "instance of the whole solver (retries in other charts, the fallback, recovery), on one core, and its ratio "
             "to the numpy floor of the same template size measured in turns in the same job (a batched LU "
             "solve of the square block with |R| right-hand sides plus the |B| × |B| eig). Errors: median "
             "log10 relative error at the real solution nearest the truth (bins of 0.1). Missed: no real "
             "solution within 1e-6 of F and every unknown. Unstable: some root still unconverged after every "
             "chart (the compiled runtime of the reduced formulation computes and judges the near-real roots "
             "only; the numpy runtimes judge all).", "",
             f"Profile {prov['profile']}, commit `{prov['git_commit']}`, {prov['date']}; jobs: kinds mp and felsolver.", "",
             "| problem | strategy | points | solutions | template | public | µs / instance | floor µs | ratio "
             "| log10 err F | log10 err unknowns | missed | unstable | scenes |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    order = [f"f+E+lambda/paper"] + [f"{d}/{st}" for d in DESCRIPTORS for st in SUFFIX]
    for key in order:
        problem, strategy = key.split("/")
        ref = paper.get(problem, {})
        if key not in rows:
            if key in wanted:
                lines.append(f"| {problem} | {strategy} | | | not computed | {_public(lit[problem])} "
                             "| | | | | | | | |")
            elif strategy == "template" and f"{problem}/reduced" not in rows:
                lines.append(f"| {problem} | — | {ref.get('dim_Xu', '')} | {ref.get('deg_Xu', '')} (paper) | "
                             f"no template yet | {_public(lit[problem])} | | | | | | | | |")
            continue
        r = rows[key]
        ok = lambda ours, theirs: f"{ours} ✓" if ours == theirs else f"{ours} ✗ (paper {theirs})"  # noqa: E731
        unknowns = ", ".join(f"{k} {v:g}" for k, v in r["median_log10_err"].items() if k != "F")
        runtime = f" ({r['runtime']})" if r.get("runtime") else ""
        if r.get("basis_selection") == "pivoted":
            runtime = runtime[:-1] + ", pivoted basis)" if runtime else " (pivoted basis)"
        if r.get("fallback_strategy"):
            runtime += f"; {100 * r['fallback'] / r['n']:.2f}% to {r['fallback_strategy']}"
        lines.append(
            f"| {problem} | {strategy}{runtime} | {ok(r['points'], ref.get('dim_Xu'))} | {ok(r['degree'], ref.get('deg_Xu'))} "
            f"| {r['shape'][0]} × {r['shape'][1]}, \\|B\\| {r['basis']} | {_public(lit[problem], r['degree'])} "
            f"| {r['us_per_instance']:.0f} | {r['us_floor']:.0f} | {r['ratio_to_floor']:.2f} "
            f"| {r['median_log10_err']['F']:g} | {unknowns} | {100 * r['missed'] / r['n']:.2f}% "
            f"| {100 * r['unstable'] / r['n']:.2f}% | {r['n']} |")
    lines += ["", "## Real solutions", "",
              "Share of the scenes with each number of real solutions (%).", ""]
    for key in order:
        if key in rows:
            r = rows[key]
            hist = ", ".join(f"{k}: {100 * c / r['n']:.1f}" for k, c in r["real_roots"].items())
            lines.append(f"- **{key}** ({r['n']} scenes): {hist}")
    lines.append("")
    lines += defaults_section(rows)
    scenarios = {key: aggregate_scenario(v) for key, v in computed.get("scenarios", {}).items() if v}
    lines += targets_section(rows, lit, scenarios)
    lines += scenario_section(computed.get("scenarios", {}))
    path = out_dir / f"{REPORT}.md"
    path.write_text("\n".join(lines))
    return path


def aggregate_scenario(results: list[dict[str, Any]]) -> dict[str, Any]:
    """The felsolver jobs of one scenario and strategy summed; the median µs per instance."""
    out: dict[str, Any] = {"n": sum(r["count"] for r in results), "jobs": len(results)}
    for key in ("real_roots", "positive_f"):
        total: dict[str, int] = {}
        for r in results:
            for k, c in r[key].items():
                total[k] = total.get(k, 0) + c
        out[key] = total
    for key in ("failed", "unstable", "fallback", "no_close_root"):
        out[key] = sum(r[key] for r in results)
    us = sorted(r["us_per_instance"] for r in results)
    out["us_per_instance"] = us[len(us) // 2]
    return out


def scenario_section(scenarios: dict[str, list[dict[str, Any]]]) -> list[str]:
    """Tables 5-10 by each f+E+λ solver of the felsolver jobs: against the paper's percentages (total
    variation distance, the sampling floor of two samples of the paper's histogram of these sizes, the
    largest deviations) and against Section 5's solver on the same scenes."""
    from .felreport import TABLES, deviations, paper_histograms, sampling_floor, tvd
    from .paperdata import load_table
    from .papers.mp import SCENARIO_STRATEGIES
    if not scenarios:
        return []
    paper = paper_histograms(load_table(PAPER_DIR / "dv-solver.json", ""))
    rows = {key: aggregate_scenario(v) for key, v in scenarios.items() if v}
    lines = ["## Section 5's experiments by each f+E+λ solver (Tables 5–10)", "",
             "Kind felsolver (`driver/felsolver.py`): the fel sweep's scenes (its seeds 1, 2, …, 1000 scenes "
             "each, the default scene reading; noise: σ = 2 px) solved by each f+E+λ solver of `driver.solvers` "
             "(the reduced and pencil ones with their fallback to Section 5's solver, counted). TVD: total "
             "variation distance from the paper's percentages; floor: its mean and 95 % quantile between two "
             "samples of the paper's own histogram of these sizes (sampling noise alone); same scenes: the "
             "TVD from Section 5's solver (strategy paper) on the same scenes, which sampling does not enter; "
             "deviations: the counts farthest from the paper, in standard errors. No close root: no real "
             "solution within 1e-6 of the true λ.", "",
             "| table | strategy | scenes | TVD | floor (mean / 95 %) | same scenes | largest deviations (count: ours, "
             "paper, z) | no close root | unstable | fallback | µs / instance |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for scenario in ("noise-free", "noise", "sideways"):
        for table, key in TABLES[scenario.replace("-", "_")]:
            for st in SCENARIO_STRATEGIES:
                r = rows.get(f"{scenario}/{st}")
                if r is None:
                    continue
                mean, q95 = sampling_floor(paper[table], r["n"])
                ref = rows.get(f"{scenario}/paper")
                same = "" if st == "paper" or ref is None or ref["n"] != r["n"] else \
                    f"{tvd(r[key], {int(k): 100.0 * v / ref['n'] for k, v in ref[key].items()}):.4f}"
                dev = "; ".join(f"{k}: {o:.2f}, {pp:.2f}, {z:+.1f}" for k, o, pp, z in deviations(r[key], paper[table]))
                lines.append(f"| {table} | {st} | {r['n']} | {tvd(r[key], paper[table]):.4f} | {mean:.4f} / {q95:.4f} "
                             f"| {same} | {dev} | {100 * r['no_close_root'] / r['n']:.2f}% "
                             f"| {100 * r['unstable'] / r['n']:.2f}% | {100 * r['fallback'] / r['n']:.2f}% "
                             f"| {r['us_per_instance']:.0f} |")
    return lines + [""]
