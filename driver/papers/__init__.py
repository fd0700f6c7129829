"""The papers and their sweeps, behind one small interface.

A paper (``dv``, ``rm``) has one or more sweeps; a :class:`Sweep` says which jobs a profile
runs, how their results assemble into the layout that ``tables/paper/*.json`` refers to, which
command recomputes a cell, and which extra sections its report pages get.  DV has two sweeps:
its algebra (``dv``, Macaulay2), the f+E+lambda solver experiments of Section 5 (``fel``,
numpy) and the minimal solvers of every problem of Tables 1-2 (``mp``, numpy).  The store labels a sweep's jobs ``<sweep>-<profile>``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from ..errors import DriverError
from ..store import JobRecord

Spec = dict[str, Any]
#: a spec's record if it holds a result of the current code, else None
ResultOf = Callable[[Spec], JobRecord | None]


@dataclass(frozen=True)
class Sweep:
    name: str                                   # "dv", "fel", "rm"
    paper: str                                  # whose tables and notes: "dv" or "rm"
    part: str                                   # "algebra" or "solver": --sweep on the command line
    tables: tuple[tuple[str, str], ...]         # (file stem in tables/paper/, prefix in the computed layout)
    jobs: Callable[[str], list[Spec]]           # profile name -> the sweep's specs
    assemble: Callable[[list[Spec], ResultOf], tuple[dict[str, Any], list[int]]]
    computed_by: str                            # for the provenance: the M2 script or Python module
    needs_m2: bool = True
    recompute: Callable[[list[Spec]], Callable[[str], str | None]] | None = None
    # extra report sections: (out_dir, computed, provenance, specs, result_of)
    sections: Callable[[Path, dict[str, Any], dict[str, Any], list[Spec], ResultOf], None] | None = None


def _sweeps() -> dict[str, tuple[Sweep, ...]]:
    from .dv import DV_SWEEP
    from .fel import FEL_SWEEP
    from .mp import MP_SWEEP
    from .rm import RM_SWEEP
    return {"dv": (DV_SWEEP, FEL_SWEEP, MP_SWEEP), "rm": (RM_SWEEP,)}


PAPER_NAMES = ("dv", "rm")
SWEEP_PARTS = ("algebra", "solver", "minimal")


def paper_sweeps(paper: str, part: str | None = None) -> tuple[Sweep, ...]:
    """The sweeps of a paper, or its one sweep ``part`` ("algebra", "solver")."""
    all_ = _sweeps()
    if paper == "fel":
        raise DriverError("the f+E+lambda experiments are DV's solver sweep: use --paper dv --sweep solver")
    if paper not in all_:
        raise DriverError(f"unknown paper {paper!r}; expected one of {', '.join(PAPER_NAMES)}")
    if part is None:
        return all_[paper]
    chosen = tuple(s for s in all_[paper] if s.part == part)
    if not chosen:
        raise DriverError(f"paper {paper!r} has no sweep {part!r}; its sweeps: "
                          f"{', '.join(s.part for s in all_[paper])}")
    return chosen


def sweep_name(sweep: Sweep, profile: str) -> str:
    return f"{sweep.name}-{profile}"
