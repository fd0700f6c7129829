"""Figures 1 and 2 of "Distortion Varieties" (Section 5.2) from the aggregated f+E+λ jobs.

Figure 1: the frequency of log10 of the relative error of λ (a) and of f (b) for noise-free data,
from the root closest to the ground truth (bins of 0.5, as ``feljobs`` records them; scenes
without any real root, or without a positive f², are counted in the caption, not drawn).
Figure 2: the number of real solutions on G''_[v] (a) and of real focal lengths from (27) (b),
noise-free data.  Written as PNG next to the tables, with matplotlib's Agg backend.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

NO_ROOT_BIN = "99"  # feljobs: the bin of scenes without a root to compare with


def _counts(hist: dict[str, int]) -> tuple[list[float], list[int], int]:
    bins = sorted((float(k), v) for k, v in hist.items() if k != NO_ROOT_BIN)
    return [b for b, _ in bins], [v for _, v in bins], hist.get(NO_ROOT_BIN, 0)


def write_figures(computed: dict[str, Any], out_dir: Path) -> list[Path]:
    """Figures 1 and 2 for the noise-free scenario; the paths written (none without that data)."""
    data = computed.get("noise_free")
    if not data:
        return []
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = data["n"]
    written = []
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    panels = ((axes[0], "log10_err_lam_counts", "(a) λ", "without a real root"),
              (axes[1], "log10_err_f_counts", "(b) f", "without a real root with f² > 0"))
    for ax, key, name, what in panels:
        x, y, missing = _counts(data[key])
        ax.bar([b + 0.25 for b in x], [v / n for v in y], width=0.45, color="#3b6ea5")
        ax.set_xlabel(f"log10 relative error of {name[4:]}")
        ax.set_ylabel("frequency")
        ax.set_title(f"{name}: {n} scenes, {missing} {what}", fontsize=10)
    fig.suptitle("Figure 1: numerical stability of the f+E+λ solver (noise-free data)")
    fig.tight_layout()
    path = out_dir / "dv-figure1.png"
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
    written.append(path)

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for ax, key, title in ((axes[0], "real_roots_counts", "(a) real solutions on G''_[v]"),
                           (axes[1], "positive_f_counts", "(b) real focal lengths from (27)")):
        hist = {int(k): v for k, v in data[key].items()}
        xs = list(range(0, 24))
        ax.bar(xs, [hist.get(k, 0) / n for k in xs], color="#a55b3b")
        ax.set_xticks(range(0, 24, 2))
        ax.set_xlabel("number of solutions")
        ax.set_ylabel("frequency")
        ax.set_title(title)
    fig.suptitle(f"Figure 2: number of real solutions, noise-free data ({n} scenes)")
    fig.tight_layout()
    path = out_dir / "dv-figure2.png"
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
    written.append(path)
    return written


def append_figures(md: Path, paths: list[Path]) -> None:
    """Link the figures from the solver's table page."""
    if not paths or not md.exists():
        return
    lines = ["", "## Figures 1 and 2 (recomputed)", ""]
    lines += [f"![{p.stem}]({p.name})" for p in paths]
    lines += ["", "From the noise-free jobs of this profile (`driver/figures.py`); the printed figures are "
              "images in the paper, so there is nothing to compare cell by cell: Tables 5 and 6 above hold "
              "the same distributions as numbers.", ""]
    md.write_text(md.read_text() + "\n".join(lines))
