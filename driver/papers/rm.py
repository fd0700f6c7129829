"""Rigid Multiview Varieties, its one sweep: the eliminations (driver/m2/rm_jobs.m2), Section 4,
and the interpolation jobs of Table 2 and Conjecture 6 (driver/interpjobs.py)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..interp import multidegrees
from ..rigidsamples import support_orbits
from ..interpjobs import class_specs, grouped_class_specs, table2_row
from ..profiles import get_profile
from ..report import insert_section
from ..store import canonical
from . import ResultOf, Spec, Sweep

TABLES = (("rm-results", ""), ("rm-table2", ""))

#: per profile: what the rm jobs compute
RM_SPECS: dict[str, dict[str, Any]] = {
    # quick leaves Remark 5's universal Groebner basis (23 minutes of gfan) and the n = 3
    # multidegree-by-multidegree check (18 minutes) to the full profile
    "quick": {"field": 32003, "seeds": {"2": [1, 2, 3, 4, 5], "3": [1], "4": [1]}, "betti3": True,
              "theorem7": True, "corollary9": True, "remark5_ugb": [], "example14_seeds": [1, 2],
              "example14_interp": {"max_total": 5, "seeds": [1]},
              "table2_classes": {"max_n": 7, "seeds": [1], "totals": list(range(2, 9))},
              "interp_multidegrees": {"n": [2], "seeds": [1], "max_total": 8},
              "section4": ["example14", "corollary13_world", "corollary13", "proposition12"]},
    "full": {"field": 32003, "seeds": {"2": list(range(1, 1001)), "3": list(range(1, 101)),
                                       "4": list(range(1, 101)), "5": [1, 2, 3]}, "betti3": True,
             # n = 5 by rigidMultiviewIdeal's Strategy "Triples" (certified; 22 minutes of CPU and
             # 9.6 GB for seed 1, so at most two such jobs fit in this machine's 23 GB at once;
             # "TwoStage" did not finish in 30 minutes), with a wall-clock limit of its own
             "strategy": {"5": "Triples"}, "timeout": {"5": 4 * 3600},
             "theorem7": True, "corollary9": True, "remark5_ugb": list(range(1, 21)),
             "example14_seeds": list(range(1, 51)),
             "example14_interp": {"max_total": 6, "seeds": list(range(1, 51))},
             "table2_classes": {"max_n": 7, "seeds": [1, 2, 3], "totals": list(range(2, 9))},
             "degree9_classes": {"max_n": 6, "seeds": [1]},
             "interp_multidegrees": {"n": [2, 3], "seeds": [1], "max_total": 8},
             "section4": ["example14", "corollary13_world", "corollary13", "proposition12"]},
}



def rm_jobs(profile: str) -> list[dict[str, Any]]:
    """The RM sweep: one job per (number of cameras, seed), and one for Section 4."""
    cfg = RM_SPECS[get_profile(profile).name]
    field = cfg["field"]
    specs: list[dict[str, Any]] = []
    for nk, seeds in cfg["seeds"].items():
        n = int(nk)
        for seed in seeds:
            opts: dict[str, Any] = {}
            if n == 2 and seed in cfg.get("remark5_ugb", []):
                opts["remark5_ugb"] = True
            if n == 3:
                opts.update({k: True for k in ("betti3", "theorem7", "corollary9") if cfg.get(k)})
            if nk in cfg.get("strategy", {}):
                opts["strategy"] = cfg["strategy"][nk]
            spec: dict[str, Any] = {"kind": "rm", "n": n, "seed": seed, "field": field}
            if nk in cfg.get("timeout", {}):
                spec["timeout"] = cfg["timeout"][nk]
            if opts:
                spec["options"] = opts
            specs.append(spec)
    # Section 4: the parts for seed 1, and Example 14 and Proposition 12 again for
    # "example14_seeds" (the paper: Example 14 with 50 camera choices)
    if cfg.get("section4"):
        specs.append({"kind": "rm_section4", "seed": 1, "field": field, "parts": list(cfg["section4"])})
    e14 = [p for p in cfg.get("section4", []) if p in ("example14", "proposition12")]
    for seed in cfg.get("example14_seeds", []):
        if seed != 1 and e14:
            specs.append({"kind": "rm_section4", "seed": seed, "field": field, "parts": e14})
    # Example 14's unlabeled rigid multiview variety by interpolation (driver/interp.py): its
    # elimination had not finished after 15 minutes
    e14i = cfg.get("example14_interp")
    if e14i:
        for seed in e14i["seeds"]:
            specs.append({"kind": "rm_interp", "model": "unlabeled", "n": 2, "seed": seed, "field": field,
                          "max_total": e14i["max_total"]})
    # the validation per multidegree: every multidegree of total degree <= 8 for n = 2 and 3 by
    # interpolation (model "rigid"), against the eliminated ideal of the same cameras
    mv = cfg.get("interp_multidegrees")
    if mv:
        specs += [{"kind": "rm_interp", "model": "rigid", "n": n, "seed": seed, "field": field,
                   "max_total": mv["max_total"]} for n in mv["n"] for seed in mv["seeds"]]
    # Table 2 and Conjecture 6 by interpolation (no elimination; driver/interpjobs.py): one job per
    # class of multidegrees involving all k cameras, k = 2..max_n, total degree <= 8
    t2 = cfg.get("table2_classes")
    if t2:
        for seed in t2["seeds"]:
            specs += class_specs(t2["max_n"], seed, field, t2["totals"])
    # degree 9: one job per number of cameras (rm_classes), which shares the pieces below
    # between the classes (Interpolation.leads)
    d9 = cfg.get("degree9_classes")
    if d9:
        for seed in d9["seeds"]:
            specs += grouped_class_specs(d9["max_n"], seed, field, [9])
    return specs


def _class_rows(spec: dict[str, Any], res: Any) -> tuple[int, list[dict[str, Any]] | None]:
    """The total degree of a class job (rm_class or rm_classes) and its class rows (None: no result)."""
    if spec["kind"] == "rm_class":
        return sum(spec["degree"]), None if res is None else [res]
    return spec["total"], None if res is None else res["classes"]


def assemble_classes(by_seed: dict[int, list[tuple[dict[str, Any], Any]]]) -> dict[str, Any]:
    """Table 2's rows (total degree <= 8) and the degree-9 check from the rm_class and rm_classes
    jobs, per seed: a row for n cameras only when every class job of k <= n cameras for that seed
    has a result (rec is None otherwise)."""
    out: dict[str, Any] = {}
    for seed, jobs in by_seed.items():
        for label, totals in (("", list(range(2, 9))), ("_degree9", [9])):
            mine = [(spec, res) for spec, res in jobs if _class_rows(spec, res)[0] in totals]
            for n in range(2, max((spec["n"] for spec, _ in mine), default=1) + 1):
                part = [(spec, res) for spec, res in mine if spec["n"] <= n]
                if any(res is None for _, res in part):
                    continue
                rows = [r for spec, res in part for r in _class_rows(spec, res)[1] or []]
                row = table2_row(n, rows, totals)
                row["jobs"] = len(part)
                row["interp_seconds"] = round(sum(res["interp_seconds"] for _, res in part), 1)
                if any(spec["kind"] == "rm_classes" for spec, _ in part):
                    row["certified"] = sum(1 for r in rows if r.get("certified"))
                out.setdefault(f"n{n}{label}", {})[str(seed)] = row
    return out


def assemble_rm(specs: list[Spec], result_of: ResultOf) -> tuple[dict[str, Any], list[int]]:
    """The rm results by number of cameras and seed (``n2/1``), Section 4 by seed, the
    interpolation rows and checks (``interp``)."""
    computed: dict[str, Any] = {}
    seeds: set[int] = set()
    classes: dict[int, list[tuple[dict[str, Any], Any]]] = {}
    for spec in specs:
        rec = result_of(spec)
        if spec["kind"] in ("rm_class", "rm_classes"):
            classes.setdefault(spec["seed"], []).append((spec, rec.result if rec is not None else None))
        if rec is None:
            continue
        computed.setdefault("m2_version", rec.m2_version)
        computed["field"] = f"ZZ/{spec['field']}" if spec["field"] else "QQ"
        if spec["kind"] == "rm":
            computed.setdefault(f"n{spec['n']}", {})[str(spec["seed"])] = rec.result
            seeds.add(spec["seed"])
        elif spec["kind"] in ("rm_class", "rm_classes"):
            continue
        elif spec["kind"] == "rm_interp" and spec["model"] == "rigid":
            computed.setdefault("interp", {}).setdefault(f"multidegrees_n{spec['n']}", {})[str(spec["seed"])] = \
                rec.result
        elif spec["kind"] == "rm_interp":
            computed.setdefault("section4", {}).setdefault(str(spec["seed"]), {})["example14_interp"] = rec.result
        else:
            computed.setdefault("section4", {}).setdefault(str(spec["seed"]), {}).update(rec.result)
    if classes:
        computed.setdefault("interp", {}).update(assemble_classes(classes))
    return computed, sorted(seeds)


def recompute_rm(specs: list[Spec]):
    """For a place like "n2/17/...", the command that recomputes that run alone."""
    by_place = {f"n{s['n']}/{s['seed']}": s for s in specs if s["kind"] == "rm"}
    by_place.update({f"section4/{s['seed']}": s for s in specs if s["kind"] == "rm_section4"})
    by_place.update({f"section4/{s['seed']}/example14_interp": s for s in specs
                     if s["kind"] == "rm_interp" and s["model"] == "unlabeled"})
    # a row by interpolation comes from many class jobs; its one-process equivalent recomputes it
    by_place.update({f"interp/n{n}/{s['seed']}": {"kind": "rm_interp", "model": "table2", "n": n, "seed": s["seed"],
                                                   "field": s["field"], "max_total": 8}
                     for s in specs if s["kind"] == "rm_class" for n in range(s["n"], 8)})
    by_place.update({f"interp/multidegrees_n{s['n']}/{s['seed']}": s for s in specs
                     if s["kind"] == "rm_interp" and s["model"] == "rigid"})
    # a degree-9 row: the job of the classes involving all n cameras (those of fewer are rows above)
    by_place.update({f"interp/n{s['n']}_degree9/{s['seed']}": s for s in specs if s["kind"] == "rm_classes"})

    def command_for(where: str) -> str | None:
        parts = where.split("/")
        spec = by_place.get("/".join(parts[:3])) or by_place.get("/".join(parts[:2]))
        return None if spec is None else f"python3 -m driver job '{canonical(spec)}'"
    return command_for


def betti_table_text(betti: dict[str, Any]) -> str:
    """A Betti table in Macaulay2's layout: columns are homological degrees, rows degree - column."""
    totals = betti["totals"]
    rows = betti["rows"]
    width = max(len(str(t)) for t in totals) + 1
    lines = ["       " + "".join(f"{i:>{width}}" for i in range(len(totals))),
             "total: " + "".join(f"{t:>{width}}" for t in totals)]
    keys = [int(r) for r in rows]
    for r in range(min(keys), max(keys) + 1):
        row = rows.get(str(r), {})
        lines.append(f"{r:>5}: " + "".join(f"{row.get(str(i), '.'):>{width}}" for i in range(len(totals))))
    return "\n".join(lines)


def append_conjecture6(page: Path, computed: dict[str, Any]) -> None:
    """Conjecture 6's formula (conjecturedGeneratorCount) against every computed count."""
    lines = ["", "## Conjecture 6", "",
             "| n | formula | computed totals (all seeds) | agrees |", "|---|---|---|---|"]
    for key in sorted((k for k in computed if k.startswith("n") and k[1:].isdigit()), key=lambda k: int(k[1:])):
        rows = list(computed[key].values())
        formula = rows[0]["conjecture6"]
        totals = sorted({r["num_gens"] for r in rows})
        lines.append(f"| {key[1:]} | {formula} | {', '.join(map(str, totals))} ({len(rows)} seeds) | "
                     f"{'✓' if totals == [formula] else '✗'} |")
    lines += conjecture6_interp_lines(computed)
    insert_section(page, "\n".join(lines) + "\n")


def paper_class(d: tuple[int, ...]) -> tuple[int, ...]:
    """The paper's class of a multidegree (RigidMultiview's classRepresentative): cameras permuted
    independently on the u and v sides, u and v swapped; the lex-largest member."""
    n = len(d) // 2
    a, b = tuple(sorted(d[:n], reverse=True)), tuple(sorted(d[n:], reverse=True))
    return max(a + b, b + a)


def multidegree_validation_lines(computed: dict[str, Any]) -> list[str]:
    """Every multidegree of total degree <= max_total (n = 2, 3): the interpolation's count of
    minimal generators against the eliminated ideal's for the same cameras (its count per paper
    class, which M2 checked to be constant on the class)."""
    lines: list[str] = []
    interp = computed.get("interp", {})
    for key in sorted(k for k in interp if k.startswith("multidegrees_n")):
        n = int(key.removeprefix("multidegrees_n"))
        for seed, res in sorted(interp[key].items(), key=lambda kv: int(kv[0])):
            elim = computed.get(f"n{n}", {}).get(seed, {}).get("classes")
            if not lines:
                lines += ["", "#### Validation per multidegree (same cameras)", "",
                          "| n | seed | multidegrees | with generators | interpolation = elimination | CPU s |",
                          "|---|---|---|---|---|---|"]
            if elim is None or not elim.get("constant_on_orbits") or res.get("skipped"):
                lines.append(f"| {n} | {seed} | - | - | not comparable (no elimination result, counts not "
                             f"constant on the paper's classes, or skipped pieces) | {res['interp_seconds']} |")
                continue
            bad, total, nonzero = {}, 0, 0
            for t in range(1, res["max_total"] + 1):
                for d in multidegrees(2 * n, t):
                    k = "".join(map(str, d))
                    ours = res["degrees"].get(k, 0)
                    theirs = elim["counts"].get("".join(map(str, paper_class(d))), 0)
                    total += 1
                    nonzero += ours > 0
                    if ours != theirs:
                        bad[k] = (ours, theirs)
            shown = dict(list(bad.items())[:10])
            lines.append(f"| {n} | {seed} | {total} (total degree <= {res['max_total']}) | {nonzero} | "
                         + ("✓" if not bad else f"✗ {len(bad)} differ (ours, elimination): {shown}")
                         + f" | {res['interp_seconds']} |")
    return lines


def conjecture6_interp_lines(computed: dict[str, Any]) -> list[str]:
    """The rows by interpolation (n up to 7), the degree-9 rows, and the validation: for the same
    cameras (randomCameras(n, RandomSeed => s)), the count of every class involving all n cameras equals
    the count of the eliminated ideal's minimal generators in that class."""
    interp = computed.get("interp", {})
    rows = sorted((k for k in interp if k[1:].isdigit()), key=lambda k: int(k[1:]))
    degree9 = sorted(k for k in interp if k.endswith("_degree9"))
    if not rows and not degree9:
        return multidegree_validation_lines(computed)
    lines = ["", "### By interpolation (driver/interp.py, one job per class of multidegrees)"]
    if rows:
        lines += ["", "| n | seed | by total degree | total | most cameras in a generator | all n cameras | jobs | CPU s |",
                  "|---|---|---|---|---|---|---|---|"]
    for key in rows:
        for seed, row in sorted(interp[key].items(), key=lambda kv: int(kv[0])):
            if row["skipped"]:
                lines.append(f"| {key[1:]} | {seed} | {len(row['skipped'])} pieces over the memory cap skipped; "
                             f"at least {row['num_gens_lower_bound']} | - | - | - | {row['jobs']} | "
                             f"{row['interp_seconds']} |")
                continue
            degs = ", ".join(f"{t}: {c}" for t, c in row["by_total_degree"].items())
            lines.append(f"| {key[1:]} | {seed} | {degs} | {row['num_gens']} | {row['max_cameras_involved']} | "
                         f"{row['involving_all']} | {row['jobs']} | {row['interp_seconds']} |")
    for key in degree9:
        for seed, row in interp[key].items():
            count = row["num_gens"] if not row["skipped"] else f"at least {row['num_gens_lower_bound']}"
            settled = f"; {row['certified']} classes settled by the leading-monomial check" if "certified" in row else ""
            skipped = f", {len(row['skipped'])} pieces skipped over the memory cap" if row["skipped"] else ""
            lines.append(f"\nTotal degree 9, n = {key[1:].split('_')[0]}, seed {seed}: {count} minimal "
                         f"generators ({row['jobs']} jobs, {row['interp_seconds']} CPU s{settled}{skipped}).")
    lines += ["", "Limits: the ranks are probabilistic (20 points beyond each rank, one prime 32003), one random "
              "camera set per number of cameras, and only the total degrees listed are examined: evidence for "
              "Conjecture 6, not a proof."]
    lines += multidegree_validation_lines(computed)
    if rows:
        lines += ["", "#### Validation against elimination (same cameras)", "",
                  "| n | seed | classes involving all n cameras | interpolation = elimination |", "|---|---|---|---|"]
    for key in rows:
        for seed, row in sorted(interp[key].items(), key=lambda kv: int(kv[0])):
            elim = computed.get(key, {}).get(seed)
            if elim is None or "classes" not in elim:
                continue
            n = int(key[1:])
            if not elim["classes"].get("constant_on_orbits"):
                lines.append(f"| {n} | {seed} | - | not comparable: the elimination's counts are not constant "
                             "on the paper's classes |")
                continue
            found = {c["class"]: c["count"] for c in row["classes"] if c["cameras"] == n}
            # the elimination reports one count per paper class (orbits of S_n x S_n x Z/2, the
            # count constant on each); each of our classes (S_n x Z/2) lies in one of them
            ours, theirs = {}, {}
            for t in row["totals"]:
                for rep, _ in support_orbits(n, t):
                    key_ = "".join(map(str, rep))
                    ours[key_] = found.get(key_, 0)
                    theirs[key_] = elim["classes"]["counts"].get("".join(map(str, paper_class(rep))), 0)
            bad = {k: (ours[k], theirs[k]) for k in ours if ours[k] != theirs[k]}
            nonzero = sum(1 for v in ours.values() if v)
            lines.append(f"| {n} | {seed} | {len(ours)} ({nonzero} with generators) | "
                         + ("✓" if not bad else "✗ (ours, elimination): " + str(bad)) + " |")
    return lines


def append_betti_tables(page: Path, computed: dict[str, Any]) -> None:
    """The computed Betti tables (the seed text merges the n = 2 and n = 3 tables)."""
    lines = ["", "## Computed Betti tables", ""]
    for n in ("n2", "n3"):
        for seed, row in sorted(computed.get(n, {}).items(), key=lambda kv: int(kv[0]))[:1]:
            if "betti" in row:
                lines += [f"{n[1:]} cameras, randomCameras({n[1:]}, RandomSeed => {seed}) over {computed['field']}:", "",
                          "```", betti_table_text(row["betti"]), "```", ""]
    insert_section(page, "\n".join(lines))


def rm_sections(out_dir: Path, computed: dict[str, Any], prov: dict[str, Any], specs: list[Spec],
                result_of: ResultOf) -> None:
    append_betti_tables(out_dir / "rm-results.md", computed)
    append_conjecture6(out_dir / "rm-table2.md", computed)


RM_SWEEP = Sweep("rm", "rm", "algebra", TABLES, rm_jobs, assemble_rm, "driver/m2/rm_jobs.m2",
                 recompute=recompute_rm, sections=rm_sections)
