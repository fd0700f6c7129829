"""The histograms the solver jobs store (driver/feljobs.py, driver/mpjobs.py): counts of values, and
log10 relative errors in bins."""

from __future__ import annotations

import numpy as np

#: the bin of a relative error that is not finite (no real solution): outside every real bin
NO_SOLUTION = 99
#: the bin of an error exactly 0, below every bin a double can reach
EXACT = -20


def counts(values: np.ndarray) -> dict[str, int]:
    """How often each value occurs, keyed by its string."""
    return {str(k): int(c) for k, c in zip(*np.unique(values, return_counts=True))}


def log10_bins(e: np.ndarray, per_decade: int) -> dict[str, int]:
    """Relative errors e >= 0 in bins of 1 / per_decade decades, each keyed by its lower end
    (floor(per_decade log10 e) / per_decade); NO_SOLUTION for e infinite or NaN, EXACT for e = 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        b = np.floor(per_decade * np.log10(np.where(e > 0, e, 1.0))) / per_decade
    b = np.where(np.isfinite(e) & (e > 0), b, NO_SOLUTION)
    b = np.where(e == 0, EXACT, b)
    return {f"{k:g}": int(c) for k, c in zip(*np.unique(b, return_counts=True))}
