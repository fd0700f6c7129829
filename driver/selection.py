"""``--only FIELD=VALUE[,VALUE...]``: a part of a profile's sweep, to run, report or retry alone."""

from __future__ import annotations

import json
from typing import Any

from .errors import DriverError


def parse_only(only: tuple[str, ...]) -> dict[str, set[str]]:
    """``("kind=rm", "n=5", "seed=1,2")`` -> ``{"kind": {"rm"}, "n": {"5"}, "seed": {"1", "2"}}``."""
    sel: dict[str, set[str]] = {}
    for item in only:
        key, eq, values = item.partition("=")
        key = key.strip()
        vals = {v.strip() for v in values.split(",") if v.strip()}
        if not eq or not key or not vals:
            raise DriverError(f"--only {item!r}: expected FIELD=VALUE[,VALUE...], e.g. --only n=5 --only seed=1,2")
        sel.setdefault(key, set()).update(vals)
    return sel


def select_jobs(specs: list[dict[str, Any]], only: tuple[str, ...], sweep: str = "the sweep") -> list[dict[str, Any]]:
    """The jobs whose top-level spec fields match every ``FIELD=VALUE[,VALUE...]`` of ``only``
    (values compared as text, a comma separating alternatives): e.g. ``("kind=rm", "n=5")`` picks
    the full profile's n = 5 eliminations, to run (and report) them alone.  The jobs keep their
    specs, so a later run of the whole sweep finds them done in the store.  A field no job has,
    or a selection that picks nothing, is an error that names the fields there are."""
    sel = parse_only(only)
    if not sel:
        return specs
    fields = sorted({k for s in specs for k, v in s.items() if not isinstance(v, (dict, list))})
    unknown = sorted(set(sel) - set(fields))
    if unknown:
        raise DriverError(f"--only: no job of {sweep} has the field(s) {', '.join(unknown)}; "
                          f"its fields are {', '.join(fields)}")

    def text(v: Any) -> str:
        return json.dumps(v) if isinstance(v, bool) else str(v)

    chosen = [s for s in specs if all(k in s and text(s[k]) in vals for k, vals in sel.items())]
    if not chosen:
        raise DriverError(f"--only {' '.join(only)} selects none of the {len(specs)} jobs of {sweep}")
    return chosen


def selection_slug(only: tuple[str, ...]) -> str:
    """A folder name for a selection's reports: ``("kind=rm", "n=5")`` -> ``"kind-rm_n-5"``."""
    sel = parse_only(only)
    return "_".join(f"{k}-{'+'.join(sorted(v))}" for k, v in sorted(sel.items()))
