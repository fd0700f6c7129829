"""The f+E+λ experiments' report sections: every scene reading side by side with Tables 5-10.

For each printed histogram (Tables 5-10) and each scene reading (driver.scenes.SCENE_MODELS) the
page shows the total variation distance (TVD, half the L1 distance of the two distributions) of
our histogram to the printed one, next to the TVD that sampling noise alone gives at the same
numbers of scenes: drawn from the paper's own histogram, ``n`` scenes on our side and the paper's
500 000 on its side (:func:`sampling_floor`).  A reading whose TVD is within that floor fits the
printed numbers as well as a second run of the paper's own experiment would.  The noise
scenario is also shown at several pixel scales (PIXEL_SCALES), and the sideways sweep (a grid over
that scenario's open parameters, SIDEWAYS_GRID) gets a page of its own.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path
from typing import Any

import numpy as np

from .paperdata import PaperTable
from .report import insert_section
from .store import canonical

#: scenario -> [(table, histogram)] as the paper prints them
TABLES: dict[str, list[tuple[str, str]]] = {
    "noise_free": [("Table5", "real_roots"), ("Table6", "positive_f")],
    "noise": [("Table7", "real_roots"), ("Table8", "positive_f")],
    "sideways": [("Table9", "real_roots"), ("Table10", "positive_f")],
}
WHAT = {"real_roots": "real solutions on G''_[v]", "positive_f": "positive real focal lengths from (27)"}

#: the sideways sweep: every combination of these values of the scene model's open parameters
#: (the rest as in the default reading), one job of ``count`` scenes per point
SIDEWAYS_GRID: dict[str, list[Any]] = {
    "spread": [0.0, 5.0, 10.0, 20.0],
    "baseline": [[0.5, 2.0], [2.0, 10.0], [10.0, 30.0]],
    "distance": [[10.0, 20.0], [20.0, 40.0], [40.0, 80.0]],
    "perturbation": ["right", "left"],
}


#: the noise scenario at these pixel scales (pixels per unit of image coordinates), one job each
PIXEL_SCALES: list[float] = [500.0, 700.0, 1000.0, 1500.0, 2000.0, 3000.0]


def pixel_points() -> list[dict[str, Any]]:
    return [{"pixels_per_unit": v} for v in PIXEL_SCALES]


def pixel_lines(computed: dict[str, Any], paper: dict[str, dict[int, float]]) -> list[str]:
    """Tables 7 and 8 against the pixel scale of the σ = 2 px noise (the paper gives none)."""
    points = sorted(computed.get("pixel_sweep", []), key=lambda p: p["params"]["pixels_per_unit"])
    if not points:
        return []
    n = min(p["n"] for p in points)
    f7, f8 = sampling_floor(paper["Table7"], n), sampling_floor(paper["Table8"], n)
    lines = ["### The pixel scale of the noise (Tables 7, 8)", "",
             "The paper adds Gaussian noise of σ = 2 pixels without saying how many pixels a unit of image "
             "coordinates is; the noise scenario of the default reading at other scales, one job each "
             f"(sampling floor at {n} scenes: Table 7 {f7[0]:.4f}, Table 8 {f8[0]:.4f}):", "",
             "| pixels per unit | σ in image units | scenes | TVD Table 7 | TVD Table 8 |", "|---|---|---|---|---|"]
    for p in points:
        v = p["params"]["pixels_per_unit"]
        lines.append(f"| {v:g} | {2 / v:.2g} | {p['n']} | {tvd(p['real_roots_counts'], paper['Table7']):.4f} | "
                     f"{tvd(p['positive_f_counts'], paper['Table8']):.4f} |")
    return lines + [""]


def sweep_points() -> list[dict[str, Any]]:
    """The sideways sweep's points: scene-model parameter dicts (every combination of SIDEWAYS_GRID)."""
    keys = list(SIDEWAYS_GRID)
    return [dict(zip(keys, values)) for values in itertools.product(*(SIDEWAYS_GRID[k] for k in keys))]


def paper_histograms(table: PaperTable) -> dict[str, dict[int, float]]:
    """Table name -> {count: printed percentage} from the DV solver's paper cells."""
    out: dict[str, dict[int, float]] = {}
    for c in table.cells:
        out.setdefault(c.row, {})[int(c.path.rsplit("/", 1)[1])] = float(c.paper)
    return out


def _vectors(counts: dict[str, int], paper: dict[int, float]) -> tuple[np.ndarray, np.ndarray, int]:
    keys = sorted(set(paper) | {int(k) for k, v in counts.items() if v})
    n = sum(counts.values())
    ours = np.array([counts.get(str(k), 0) for k in keys], dtype=float) / max(n, 1)
    p = np.array([paper.get(k, 0.0) for k in keys])
    return ours, p / p.sum(), n


def tvd(counts: dict[str, int], paper: dict[int, float]) -> float:
    """Total variation distance between a histogram of counts and printed percentages (normalized:
    the printed ones are rounded and need not add up to 100)."""
    ours, p, _ = _vectors(counts, paper)
    return 0.5 * float(np.abs(ours - p).sum())


def sampling_floor(paper: dict[int, float], n: int, n_paper: int = 500000, sims: int = 2000,
                   seed: int = 0) -> tuple[float, float]:
    """Mean and 95% quantile of the TVD between two samples of the paper's own histogram, of ``n``
    and ``n_paper`` scenes: what sampling noise alone gives (seeded, so reports reproduce)."""
    p = np.array([paper[k] for k in sorted(paper)])
    p = p / p.sum()
    rng = np.random.default_rng(seed)
    a = rng.multinomial(n, p, size=sims) / n
    b = rng.multinomial(n_paper, p, size=sims) / n_paper
    d = 0.5 * np.abs(a - b).sum(axis=1)
    return float(d.mean()), float(np.quantile(d, 0.95))


def odd_share(counts: dict[str, int] | dict[int, float]) -> float:
    """The share of odd counts in a histogram (counts or percentages)."""
    total = sum(counts.values())
    return sum(v for k, v in counts.items() if int(k) % 2) / total if total else 0.0


def _z(ours: np.ndarray, p: np.ndarray, n: int, n_paper: int) -> np.ndarray:
    """Two-proportion z statistics (pooled standard error) of ours (n scenes) against the paper's."""
    pooled = (ours * n + p * n_paper) / (n + n_paper)
    se = np.sqrt(np.maximum(pooled * (1 - pooled), 1e-300) * (1 / max(n, 1) + 1 / n_paper))
    return (ours - p) / se


def deviations(counts: dict[str, int], paper: dict[int, float], n_paper: int = 500000,
               top: int = 3) -> list[tuple[int, float, float, float]]:
    """The ``top`` counts farthest from the paper in standard errors of the difference of two
    sample proportions: (count, ours %, paper %, z)."""
    ours, p, n = _vectors(counts, paper)
    keys = sorted(set(paper) | {int(k) for k, v in counts.items() if v})
    z = _z(ours, p, n, n_paper)
    order = np.argsort(-np.abs(z))[:top]
    return [(keys[i], 100 * ours[i], 100 * p[i], float(z[i])) for i in order]


def readings_rows(computed: dict[str, Any], paper: dict[str, dict[int, float]], default: str
                  ) -> list[dict[str, Any]]:
    """Per table and reading: scenes, TVD, the sampling floor and the largest deviations."""
    rows = []
    for reading, by_scenario in sorted(computed.get("readings", {}).items(), key=lambda kv: kv[0] != default):
        for scenario, tables in TABLES.items():
            agg = by_scenario.get(scenario)
            if not agg:
                continue
            for table, key in tables:
                counts = agg[key + "_counts"]
                mean, q95 = sampling_floor(paper[table], agg["n"])
                rows.append({"table": table, "reading": reading, "n": agg["n"], "tvd": tvd(counts, paper[table]),
                             "floor": mean, "floor95": q95, "deviations": deviations(counts, paper[table])})
    return rows


def cell_z(counts: dict[str, int], paper: dict[int, float], k: int, n_paper: int = 500000) -> tuple[float, float, float]:
    """One count's (ours %, paper %, z)."""
    ours, p, n = _vectors(counts, paper)
    i = sorted(set(paper) | {int(c) for c, v in counts.items() if v}).index(k)
    return 100 * ours[i], 100 * p[i], float(_z(ours[i:i + 1], p[i:i + 1], n, n_paper)[0])


#: the counts of Tables 5 and 7 that came out low with the centre reading at 500 000 scenes
LOW_COUNTS = (3, 5, 7)


def low_counts_lines(computed: dict[str, Any], paper: dict[str, dict[int, float]], default: str) -> list[str]:
    """Tables 5 and 7 at the counts 3, 5, 7 for every reading: ours, the paper's, z."""
    readings = sorted(computed.get("readings", {}).items(), key=lambda kv: kv[0] != default)
    rows = []
    for table, scenario in (("Table5", "noise_free"), ("Table7", "noise")):
        for name, by in readings:
            if scenario in by:
                agg = by[scenario]
                cells = [cell_z(agg["real_roots_counts"], paper[table], k) for k in LOW_COUNTS]
                rows.append(f"| {table} | {name} | {agg['n']} | "
                            + " | ".join(f"{o:.3g} / {p:.3g} ({z:+.1f})" for o, p, z in cells) + " |")
    if not rows:
        return []
    return ["Tables 5 and 7 at the counts 3, 5, 7 (low with the centre reading in the earlier full profile): "
            "ours % / paper % (z, standard errors of the difference).", "",
            "| table | reading | scenes | " + " | ".join(f"{k} real solutions" for k in LOW_COUNTS) + " |",
            "|---|---|---|" + "---|" * len(LOW_COUNTS)] + rows + [""]


def readings_section(computed: dict[str, Any], table: PaperTable, default: str, pictures: list[Path]) -> str:
    """Markdown: every reading's TVD to Tables 5-10 with the sampling floor, and the overlay pictures."""
    paper = paper_histograms(table)
    rows = readings_rows(computed, paper, default)
    if not rows:
        return ""
    lines = ["## Scene readings side by side", "",
             "The cells above are those of the default reading "
             f"(`{default}`, driver/scenes.py). Each reading of the paper's scene description "
             "(driver.scenes.SCENE_MODELS) against each printed histogram: the total variation distance "
             "(TVD) of ours to the printed one, and the TVD that sampling noise alone gives between "
             "two runs of the paper's own histogram of these sizes (our n, the paper's 500 000; mean and "
             "95% quantile of 2000 draws). A ratio near 1 means the reading fits the printed numbers as "
             "well as a rerun of the paper's experiment would; z is a count's difference in standard "
             "errors.", "",
             "| table | reading | scenes | TVD | floor (mean) | floor (95%) | TVD / floor | largest deviations: count ours% / paper% (z) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: (int(r["table"][5:]), r["reading"] != default)):
        dev = "; ".join(f"{k}: {o:.3g} / {p:.3g} ({z:+.1f})" for k, o, p, z in r["deviations"])
        lines.append(f"| {r['table']} | {r['reading']} | {r['n']} | {r['tvd']:.4f} | {r['floor']:.4f} | "
                     f"{r['floor95']:.4f} | {r['tvd'] / r['floor']:.1f} | {dev} |")
    lines.append("")
    lines += low_counts_lines(computed, paper, default)
    lines += pixel_lines(computed, paper)
    if pictures:
        lines += ["Our histograms (each reading) over the paper's:", ""]
        lines += [f"![{p.stem}]({p.name})" for p in pictures]
        lines.append("")
    return "\n".join(lines)


def write_overlays(computed: dict[str, Any], table: PaperTable, out_dir: Path, default: str) -> list[Path]:
    """One PNG per scenario: the paper's two histograms as bars, each reading's as markers."""
    readings = computed.get("readings", {})
    if not readings:
        return []
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    paper = paper_histograms(table)
    written = []
    styles = {default: ("#c0392b", "o")}
    others = iter([("#2471a3", "s"), ("#7d3c98", "^"), ("#229954", "D")])
    for scenario, tables in TABLES.items():
        present = [(name, by[scenario]) for name, by in sorted(readings.items(), key=lambda kv: kv[0] != default)
                   if scenario in by]
        if not present:
            continue
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
        for ax, (tname, key) in zip(axes, tables):
            ph = paper[tname]
            xs = sorted(ph)
            ax.bar(xs, [ph[k] for k in xs], color="#d5d8dc", edgecolor="#808b96", label="paper (500 000)")
            for name, agg in present:
                color, marker = styles.get(name) or styles.setdefault(name, next(others))
                counts = agg[key + "_counts"]
                ks = sorted(set(xs) | {int(k) for k, v in counts.items() if v})
                d = tvd(counts, ph)
                ax.plot(ks, [100 * counts.get(str(k), 0) / agg["n"] for k in ks], marker=marker, ls="-", lw=1,
                        ms=5, mfc="none", color=color, label=f"{name} (n = {agg['n']}, TVD {d:.3f})")
            ax.set_title(f"{tname}: {WHAT[key]}", fontsize=10)
            ax.set_xlabel("number of solutions")
            ax.set_ylabel("% of scenes")
            ax.set_xticks(range(0, max(xs) + 2, 2))
            ax.set_ylim(0, 1.55 * max(ph.values()))      # headroom: the legend above the histograms
            ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
        fig.suptitle(f"f+E+λ, {scenario.replace('_', '-')} scenes: our readings over the paper's histograms")
        fig.tight_layout()
        path = out_dir / f"dv-solver-{scenario.replace('_', '-')}.png"
        fig.savefig(path, dpi=100, metadata={"Software": None})
        plt.close(fig)
        written.append(path)
    return written


def _fmt_param(v: Any) -> str:
    return f"[{v[0]:g}, {v[1]:g}]" if isinstance(v, list) else f"{v:g}" if isinstance(v, float) else str(v)


def write_sweep_page(path: Path, computed: dict[str, Any], table: PaperTable, prov: dict[str, Any]) -> bool:
    """tables/reproduced/dv-sideways-sweep.md: TVD of every grid point to Tables 9 and 10, the
    sensitivity to each parameter, and the closest point; False if the sweep has no results."""
    points = computed.get("sideways_sweep", [])
    if not points:
        return False
    paper = paper_histograms(table)
    keys = list(SIDEWAYS_GRID)
    rows = []
    for pt in points:
        t9, t10 = tvd(pt["real_roots_counts"], paper["Table9"]), tvd(pt["positive_f_counts"], paper["Table10"])
        rows.append({**pt, "t9": t9, "t10": t10, "odd": odd_share(pt["positive_f_counts"])})
    n = min(r["n"] for r in rows)
    f9, f10 = sampling_floor(paper["Table9"], n), sampling_floor(paper["Table10"], n)
    rows.sort(key=lambda r: r["t9"] + r["t10"])
    best = rows[0]
    within = [r for r in rows if r["t9"] <= f9[1] and r["t10"] <= f10[1]]
    lines = ["# DV solver: the close-to-sideways scenario swept over its open parameters", "",
             "Section 5.2 says only that both cameras first point in the same direction, are translated "
             "laterally, and are then perturbed by 0.01 degrees (Tables 9, 10). This sweep runs the "
             "f+E+λ solver on the sideways scenes of every point of a grid over the choices the paper "
             "leaves open (driver/felreport.py SIDEWAYS_GRID; the other parameters as in the default "
             "reading of driver/scenes.py): `spread`, where the first camera looks (a point uniform in "
             "[-spread, spread]^3); `baseline`, the range of the lateral translation's length; "
             "`distance`, the range of the first camera's distance from its look-at point; "
             "`perturbation`, how the 0.01° rotation is applied (right: P·diag(Q, 1) as the paper words "
             "it, left: Q·P, about the camera centre). One job per point, all with the same seed, in the "
             "results store.", "",
             f"Sampling floor at {n} scenes against the paper's 500 000 (mean / 95% quantile of the TVD "
             f"between two samples of the paper's own histogram): Table 9 {f9[0]:.4f} / {f9[1]:.4f}, "
             f"Table 10 {f10[0]:.4f} / {f10[1]:.4f}.", ""]
    if within:
        lines += [f"**{len(within)} of {len(rows)} points fit both tables within the 95% sampling floor**; "
                  "the closest is listed first below.", ""]
    else:
        lines += [f"**No point of the {len(rows)} comes within the sampling floor.** The closest, "
                  + ", ".join(f"{k} {_fmt_param(best['params'][k])}" for k in keys)
                  + f", has TVD {best['t9']:.4f} to Table 9 ({best['t9'] / f9[0]:.1f} times the floor) and "
                  f"{best['t10']:.4f} to Table 10 ({best['t10'] / f10[0]:.1f} times). Tables 9 and 10 are "
                  "therefore not reproduced by any scene model of this grid, and their difference from ours "
                  "is not a finding about the paper: the paper's sideways scenes differ from all of these in "
                  "a way its text does not let us recover.", ""]
    lines += [f"Table 10 has odd numbers of positive focal lengths in {100 * odd_share(paper['Table10']):.1f}% of "
              "the scenes (its histogram is jagged: 3, 5, 7, 9 above their even neighbours); the grid's points "
              f"range from {100 * min(r['odd'] for r in rows):.1f}% to {100 * max(r['odd'] for r in rows):.1f}% "
              f"(Table 6, general motion: {100 * odd_share(paper['Table6']):.1f}%). The number of real "
              "solutions is always odd (23 less the conjugate pairs), so the count of positive focal lengths "
              "is odd exactly when the real solutions with f² <= 0 are even in number (none among them).", ""]
    lines += ["## Sensitivity", "",
              "For each parameter and value: the mean and the smallest TVD over the points with that value "
              "(the other parameters over the whole grid).", "",
              "| parameter | value | Table 9 mean | Table 9 min | Table 10 mean | Table 10 min |",
              "|---|---|---|---|---|---|"]
    for k in keys:
        for v in SIDEWAYS_GRID[k]:
            sel = [r for r in rows if r["params"][k] == v]
            if sel:
                a, b = [r["t9"] for r in sel], [r["t10"] for r in sel]
                lines.append(f"| {k} | {_fmt_param(v)} | {np.mean(a):.4f} | {min(a):.4f} | "
                             f"{np.mean(b):.4f} | {min(b):.4f} |")
    lines += ["", "## Every point (closest first)", "",
              "| " + " | ".join(keys) + " | scenes | TVD Table 9 | TVD Table 10 | odd share (Table 10) | recompute |",
              "|" + "---|" * (len(keys) + 5)]
    for r in rows:
        spec = {"kind": "fel", "scenario": "sideways", "seed": r["seed"], "count": r["n"], "scene": r["scene"]}
        lines.append("| " + " | ".join(_fmt_param(r["params"][k]) for k in keys)
                     + f" | {r['n']} | {r['t9']:.4f} | {r['t10']:.4f} | {100 * r['odd']:.1f}% | `python3 -m driver job '{canonical(spec)}'` |")
    lines += ["", "## Provenance", "", "```json", json.dumps(prov, indent=1), "```", ""]
    path.write_text("\n".join(lines))
    return True
def median_bin(hist: dict[str, int]) -> str:
    """The bin (log10 relative error, bins of 0.5; "99" = no root) holding the median."""
    items = sorted((float(k), c) for k, c in hist.items())
    half, run = sum(c for _, c in items) / 2, 0
    for k, c in items:
        run += c
        if run >= half:
            return "no root" if k == 99 else f"[{k:g}, {k + 0.5:g})"
    return "-"


def append_stability(page: Path, computed: dict[str, Any]) -> None:
    """Per scenario: instances flagged (degenerate data, singular template), left unstable after
    every chart, without a real root within 1e-6 of the true λ, and the median errors."""
    lines = ["", "## Stability of the solver", "",
             "| scenario | scenes | flagged | unstable | no root within 1e-6 of λ | median log10 error of λ | of f | solver code |",
             "|---|---|---|---|---|---|---|---|"]
    for key, agg in sorted(computed.items()):
        if not isinstance(agg, dict) or "n" not in agg:
            continue
        n = agg["n"]
        lines.append(f"| {key.replace('_', '-')} | {n} | {agg['failed']} | {agg.get('unstable', 0)} | "
                     f"{agg['no_close_root']} ({100 * agg['no_close_root'] / n:.3f}%) | "
                     f"{median_bin(agg['log10_err_lam_counts'])} | {median_bin(agg['log10_err_f_counts'])} | "
                     f"{', '.join(agg.get('backends', ['numpy']))} |")
    lines += ["", "With noise the true λ is not a root, so the three columns before the last measure the noise "
              "there.  Solver code: c is the compiled kernel (driver/fel_kernel.c), numpy the fallback "
              "(driver/minimal.py, backend).", ""]
    insert_section(page, "\n".join(lines) + "\n")


def append_fel_sections(out_dir: Path, computed: dict[str, Any], table: PaperTable, prov: dict[str, Any]) -> None:
    """The solver page's extra sections (stability, every reading against Tables 5-10 with the
    overlay pictures, Figures 1-2) and the sideways sweep's page, linked from it."""
    from .figures import append_figures, write_figures
    page = out_dir / "dv-solver.md"
    append_stability(page, computed)
    default = computed.get("default_reading", "")
    pictures = write_overlays(computed, table, out_dir, default)
    section = readings_section(computed, table, default, pictures)
    sweep = out_dir / "dv-sideways-sweep.md"
    if write_sweep_page(sweep, computed, table, prov):
        section += (f"\nThe sideways scenario's open parameters are swept in [{sweep.name}]({sweep.name}) "
                    f"({len(computed['sideways_sweep'])} points).\n")
    if section:
        insert_section(page, section)
    append_figures(page, write_figures(computed, out_dir))
