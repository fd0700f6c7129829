"""Cell-by-cell comparison with the papers and the Markdown report in tables/reproduced/."""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from .paperdata import Cell, PaperTable, resolve_items, terms_present

OK, BAD, MISSING = "✓", "✗", "—"


@dataclass
class Verdict:
    cell: Cell
    ours: list[Any]
    note: str | None
    places: list[str] | None = None  # where each value of ``ours`` was found (path with seeds)

    n: int | None = None  # "percent" cells: the number of our samples

    @property
    def status(self) -> str:
        if not self.ours:
            return MISSING
        if self.cell.kind == "percent":
            tol = percent_tolerance(self.cell, self.n)
            return OK if all(abs(v - self.cell.paper) <= tol for v in self.ours) else BAD
        return OK if all(v == self.cell.paper for v in self.ours) else BAD


def percent_tolerance(cell: Cell, n: int | None) -> float:
    """3 standard errors of the difference of two sample percentages (ours with n samples, the
    paper's with n_paper), at the paper's fraction, plus half a unit of its last printed digit."""
    import math
    p = cell.paper / 100.0
    n_paper = cell.extra.get("n_paper", 500000)
    var = p * (1 - p) * ((1.0 / n if n else 0.0) + 1.0 / n_paper)
    printed = str(cell.extra.get("printed", cell.paper))
    digits = len(printed.split(".")[1]) if "." in printed else 0
    return 100.0 * 3.0 * math.sqrt(var) + 0.5 * 10.0 ** (-digits)


def compare(table: PaperTable, computed: dict[str, Any], notes: dict[str, Any]) -> list[Verdict]:
    cell_notes = notes.get("cells", {})
    out = []
    for c in table.cells:
        items = resolve_items(computed, c.path, c.default)
        ours = [v for _, v in items]
        if c.kind == "terms":  # a printed list of terms: how many of them do we find?
            ours = [terms_present(c.paper, o) for o in ours]
            c = replace(c, paper=len(c.paper))
        n = None
        if c.kind == "percent":
            ns = [v for _, v in resolve_items(computed, c.path.split("/")[0] + "/n")]
            n = ns[0] if ns else None
        out.append(Verdict(c, ours, cell_notes.get(c.ident), [w for w, _ in items], n))
    return out


def deviating_runs(verdicts: list[Verdict], command_for=None) -> list[str]:
    """One line per run (seed) whose value differs from the paper, for cells over many seeds,
    with a command that recomputes that run alone."""
    lines = []
    for v in verdicts:
        if "*" not in v.cell.path or v.places is None or len(v.ours) < 2:
            continue
        for where, value in zip(v.places, v.ours):
            if value != v.cell.paper:
                cmd = command_for(where) if command_for else None
                lines.append(f"- `{v.cell.ident}` at `{where}`: {_fmt(value)} (paper {_fmt(v.cell.paper)})"
                             + (f"; recompute: `{cmd}`" if cmd else ""))
    return lines


def _fmt(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, dict)):
        return json.dumps(v, sort_keys=True).replace(" ", "")
    return str(v)


def _ours(v: Verdict) -> str:
    if v.cell.kind == "percent" and v.ours:
        return f"{v.ours[0]:.3g} (± {percent_tolerance(v.cell, v.n):.2g}, n = {v.n})"
    distinct = []
    for x in v.ours:
        if x not in distinct:
            distinct.append(x)
    if not distinct:
        return "not computed"
    text = " / ".join(_fmt(x) for x in distinct)
    if len(v.ours) > 1:
        text += f" ({len(v.ours)} seeds)" if len(distinct) == 1 else f" (differs across {len(v.ours)} seeds)"
    return text


def _mark(v: Verdict) -> str:
    mark = v.status
    if v.note:
        mark += f" [{v.note}]"
    return mark


def render_table(table: PaperTable, verdicts: list[Verdict]) -> str:
    """A grid: one line per printed row, each cell 'ours ✓' or 'ours ✗ (paper p)'."""
    by_id = {v.cell.ident: v for v in verdicts}
    cols = table.columns
    lines = ["| row | " + " | ".join(c["label"] for c in cols) + " |",
             "|---|" + "---|" * len(cols)]
    for r in table.rows:
        cells = []
        for c in cols:
            v = by_id[f"{table.name}/{r['key']}/{c['key']}"]
            text = f"{_ours(v)} {_mark(v)}"
            if v.status != OK:
                text += f" (paper {_fmt(v.cell.paper)}{', blank' if v.cell.blank else ''})"
            elif v.cell.blank:
                text += " (blank)"
            cells.append(text)
        lines.append(f"| {r['label']} (`{r['key']}`) | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def render_cells(verdicts: list[Verdict]) -> str:
    lines = ["| where | statement | paper | ours | |", "|---|---|---|---|---|"]
    for v in verdicts:
        lines.append(f"| {v.cell.row} | {v.cell.label} | {_fmt(v.cell.paper)} | {_ours(v)} | {_mark(v)} |")
    return "\n".join(lines)


def render_findings(used: set[str], notes: dict[str, Any]) -> str:
    findings = notes.get("findings", {})
    out = []
    for key in sorted(used):
        f = findings.get(key)
        if f is None:
            out.append(f"### [{key}]\n\n(no explanation recorded)\n")
            continue
        out.append(f"### [{key}] {f['title']}\n\n{f['text']}\n")
        if f.get("session"):
            out.append("Rerun (from the repository root, `M2 -q`):\n\n```m2\n" + f["session"].strip() + "\n```\n")
        if f.get("shell"):
            out.append("Rerun (from the repository root):\n\n```sh\n" + f["shell"].strip() + "\n```\n")
    return "\n".join(out)


def counts(verdicts: list[Verdict]) -> dict[str, int]:
    res = {OK: 0, BAD: 0, MISSING: 0}
    for v in verdicts:
        res[v.status] += 1
    return res


def insert_section(page: Path, text: str) -> None:
    """Put ``text`` into a table's page just before its provenance (at the end if it has none)."""
    body = page.read_text()
    marker = "## Provenance"
    page.write_text(body.replace(marker, text + "\n" + marker, 1) if marker in body else body + text)


def write_table_report(out_dir: Path, stem: str, table: PaperTable, verdicts: list[Verdict],
                       notes: dict[str, Any], prov: dict[str, Any], command_for=None) -> dict[str, int]:
    body = render_table(table, verdicts) if table.rows else render_cells(verdicts)
    used = {v.note for v in verdicts if v.note} | set(notes.get("always", {}).get(table.name, []))
    unexplained = [v for v in verdicts if v.status == BAD and not v.note]
    c = counts(verdicts)
    parts = [f"# {table.name}: {table.title}", "",
             f"Source: `tables/paper/{table.source_file}` ({table.location}). "
             f"Each cell shows our computed value and {OK} when it equals the printed one, "
             f"{BAD} with the paper's value beside it when it does not. "
             "Counts, degrees and Betti numbers are compared exactly.", ""]
    for k, text in table.notes.items():
        parts.append(f"Note ({k}): {text}")
        parts.append("")
    parts += [body, "",
              f"**{c[OK]} {OK}, {c[BAD]} {BAD}, {c[MISSING]} not computed.**", ""]
    if unexplained:
        parts.append("Unexplained mismatches: " + ", ".join(f"`{v.cell.ident}`" for v in unexplained))
        parts.append("")
    deviating = deviating_runs(verdicts, command_for)
    if deviating:
        parts += ["## Runs that deviate", "",
                  "A statement over many random choices holds only when every run agrees. These runs do not:", ""]
        parts += deviating + [""]
    if used:
        parts += ["## Findings", "", render_findings(used, notes)]
    parts += ["## Provenance", "", "```json", json.dumps(prov, indent=1), "```", ""]
    (out_dir / f"{stem}.md").write_text("\n".join(parts))
    return c
