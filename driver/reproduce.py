"""`avdriver reproduce`: recompute the papers' tables and write tables/reproduced/."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from . import REPO_ROOT
from .errors import DriverError
from .m2run import run_script
from .paperdata import PAPER_DIR, load_notes, load_table
from .provenance import provenance
from .report import BAD, MISSING, OK, compare, write_table_report


@dataclass(frozen=True)
class Profile:
    name: str
    seeds: tuple[int, ...]
    eliminate: bool
    description: str


PROFILES: dict[str, Profile] = {
    "quick": Profile("quick", (1, 2), True,
                     "every table row once (deterministic), random examples for 2 seeds; minutes on 2 cores"),
    "full": Profile("full", tuple(range(1, 11)), True,
                    "every table row once, random examples for 10 seeds"),
}

#: paper -> (M2 script, [(paper file stem, computed prefix)])
PAPERS: dict[str, tuple[str, list[tuple[str, str]]]] = {
    "dv": ("dv_tables.m2", [("dv-table1", "table1"), ("dv-table2", "table2"),
                            ("dv-table3", "table3"), ("dv-examples", "examples")]),
    "rm": ("rm_tables.m2", [("rm-results", ""), ("rm-table2", "")]),
}

#: per paper and profile: the M2 spec
RM_SPECS: dict[str, dict[str, Any]] = {
    "quick": {"field": 32003, "seeds": {"2": [1, 2, 3, 4, 5], "3": [1], "4": [1]}, "betti3": True,
              "theorem7": True, "section4": ["example14", "corollary13_world", "corollary13"]},
    "full": {"field": 32003, "seeds": {"2": list(range(1, 1001)), "3": list(range(1, 101)),
                                       "4": list(range(1, 101)), "5": list(range(1, 21))}, "betti3": True,
             "theorem7": True, "corollary9": True, "section4": ["example14", "example14_rigid", "corollary13_world", "corollary13", "proposition12"]},
}


def get_profile(name: str) -> Profile:
    if name not in PROFILES:
        raise DriverError(f"unknown profile {name!r}; expected one of {', '.join(PROFILES)}")
    return PROFILES[name]


def reproduce(paper: str, profile_name: str, out_dir: Path, timeout: float, command: str,
              log=print) -> dict[str, dict[str, int]]:
    if paper not in PAPERS:
        raise DriverError(f"unknown paper {paper!r}; expected one of {', '.join(PAPERS)}")
    profile = get_profile(profile_name)
    script, tables = PAPERS[paper]
    out_dir.mkdir(parents=True, exist_ok=True)
    if paper == "rm":
        spec = RM_SPECS[profile.name]
    else:
        spec = {"seeds": list(profile.seeds), "eliminate": profile.eliminate,
                "tables": [prefix for _, prefix in tables]}
    log(f"[{paper}] computing with M2 ({profile.name} profile) ...")
    t0 = time.monotonic()
    computed = run_script(script, spec, timeout=timeout)
    log(f"[{paper}] M2 finished in {time.monotonic() - t0:.0f} s")
    prov = provenance(profile.name, spec["seeds"], command)
    prov["m2_script"] = f"driver/m2/{script}"
    (out_dir / f"{paper}-computed.json").write_text(json.dumps({"provenance": prov, "computed": computed},
                                                               indent=1, sort_keys=True))
    notes = load_notes(paper)
    summary: dict[str, dict[str, int]] = {}
    for stem, _prefix in tables:
        table = load_table(PAPER_DIR / f"{stem}.json", _prefix)
        verdicts = compare(table, computed, notes)
        summary[stem] = write_table_report(out_dir, stem, table, verdicts, notes, prov)
        c = summary[stem]
        log(f"[{paper}] {stem}: {c[OK]} {OK}  {c[BAD]} {BAD}  {c[MISSING]} not computed")
    if "table3_printed_u33" in computed:
        append_printed_u33(out_dir / "dv-table3.md", computed)
    if paper == "rm":
        append_betti_tables(out_dir / "rm-results.md", computed)
        append_conjecture6(out_dir / "rm-table2.md", computed)
    write_summary(out_dir, paper, summary, prov)
    return summary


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
    text = page.read_text()
    page.write_text(text.replace("## Provenance", "\n".join(lines) + "\n\n## Provenance", 1))


def append_betti_tables(page: Path, computed: dict[str, Any]) -> None:
    """The computed Betti tables (the seed text merges the n = 2 and n = 3 tables)."""
    lines = ["", "## Computed Betti tables", ""]
    for n in ("n2", "n3"):
        for seed, row in sorted(computed.get(n, {}).items(), key=lambda kv: int(kv[0]))[:1]:
            if "betti" in row:
                lines += [f"{n[1:]} cameras, randomCameras({n[1:]}, Seed => {seed}) over {computed['field']}:", "",
                          "```", betti_table_text(row["betti"]), "```", ""]
    text = page.read_text()
    page.write_text(text.replace("## Provenance", "\n".join(lines) + "\n## Provenance", 1))


def append_printed_u33(page: Path, computed: dict[str, Any]) -> None:
    """Table 3 once more with u_33 exactly as printed in (22), to show which reading fits."""
    lines = ["", "## Variant: u_33 as printed in (22)", "",
             "(22) prints (1,0,1,0) and (0,1,0,1) in u_33, where the product of the two cameras' factors "
             "gives (1,1,0,0) and (0,0,1,1). The table above uses the configuration derived from (22); "
             "with the printed exponent sets the degrees (Proposition 4.2 + Theorem 3.2) would be:", "",
             "| row | degree, derived u_33 | degree, printed u_33 |", "|---|---|---|"]
    for desc, var in sorted(computed["table3_printed_u33"].items()):
        lines.append(f"| `{desc}` | {computed['table3'][desc]['deg_Xu']} | {var['deg_Xu']} |")
    lines.append("")
    text = page.read_text()
    marker = "## Provenance"
    page.write_text(text.replace(marker, "\n".join(lines) + "\n" + marker, 1))


def write_summary(out_dir: Path, paper: str, summary: dict[str, dict[str, int]], prov: dict[str, Any]) -> None:
    path = out_dir / "README.md"
    rows = {}
    if path.exists():  # keep the other papers' lines
        for line in path.read_text().splitlines():
            if line.startswith("| [") and "](" in line:
                rows[line.split("]")[0][3:]] = line
    for stem, c in summary.items():
        rows[stem] = f"| [{stem}]({stem}.md) | {c[OK]} | {c[BAD]} | {c[MISSING]} | {prov['profile']} | {prov['date']} |"
    text = ["# Reproduced tables", "",
            "Written by `make reproduce-tables` (`avdriver reproduce`). Every number is computed by the",
            "packages; the papers' numbers in `tables/paper/` are only compared against. A ✗ is a",
            "disagreement, explained under Findings in its table's page with an M2 session to rerun.", "",
            "| table | ✓ | ✗ | not computed | profile | date |", "|---|---|---|---|---|---|"]
    text += [rows[k] for k in sorted(rows)]
    text += ["", f"Last run ({paper}): commit `{prov['git_commit']}`, Macaulay2 {prov['m2_version']}, "
             f"{prov['gfan_version']}, seeds {prov['seeds']}. Each table page has its own provenance.", ""]
    path.write_text("\n".join(text))
