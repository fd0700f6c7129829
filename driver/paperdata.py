"""The papers' numbers (tables/paper/*.json) and how they map onto computed results.

A table file has ``columns`` (each with the ``field`` of a computed row it is
compared with) and ``rows`` (each with the ``key`` of a computed row).  An
examples file has ``cells``, each with an explicit ``path`` into the computed
JSON; ``*`` in a path stands for every random seed.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from . import REPO_ROOT
from .errors import DriverError

PAPER_DIR = REPO_ROOT / "tables" / "paper"
NOTES_DIR = REPO_ROOT / "tables" / "notes"

_MISSING = object()


@dataclass
class Cell:
    """One printed number and where its computed counterpart lives."""

    table: str
    row: str
    column: str
    label: str
    paper: Any
    path: str
    default: Any = _MISSING
    blank: bool = False
    kind: str = "value"
    extra: dict[str, Any] = field(default_factory=dict)  # "percent" cells: printed text, n_paper

    @property
    def ident(self) -> str:
        return f"{self.table}/{self.row}/{self.column}"


@dataclass
class PaperTable:
    name: str
    title: str
    location: str
    source_file: str
    cells: list[Cell] = field(default_factory=list)
    columns: list[dict[str, Any]] = field(default_factory=list)
    rows: list[dict[str, Any]] = field(default_factory=list)
    notes: dict[str, str] = field(default_factory=dict)


def load_table(path: Path, prefix: str) -> PaperTable:
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise DriverError(f"cannot read paper table {path}: {exc}") from exc
    table = PaperTable(name=data["table"], title=data.get("title", ""), location=data.get("location", ""),
                       source_file=path.name, columns=data.get("columns", []), rows=data.get("rows", []),
                       notes=data.get("notes", {}))
    if "cells" in data:  # examples: explicit paths
        for c in data["cells"]:
            row, _, column = c["key"].partition("/")
            table.cells.append(Cell(table.name, row, column or "value", c["label"], c["value"], c["path"],
                                    kind=c.get("kind", "value"),
                                    extra={k: c[k] for k in ("printed", "n_paper") if k in c}))
        return table
    for r in data["rows"]:
        base = r.get("path", f"{prefix}/{r['key']}")  # a row may name its own place, e.g. "n2/*"
        for col in data["columns"]:
            table.cells.append(Cell(table.name, r["key"], col["key"], col["label"], r["cells"][col["key"]],
                                    f"{base}/{col['field']}", col.get("default", _MISSING),
                                    col["key"] in r.get("blank", [])))
    return table


def resolve(data: Any, path: str, default: Any = _MISSING) -> list[Any]:
    """All values at ``path`` ("a/b/*/c"); a missing last key gives ``default``."""
    return [v for _, v in resolve_items(data, path, default)]


def _sort_key(k: str) -> tuple[int, Any]:
    return (0, int(k)) if k.isdigit() else (1, k)


def resolve_items(data: Any, path: str, default: Any = _MISSING) -> list[tuple[str, Any]]:
    """Like :func:`resolve`, with each value's place: the path with ``*`` replaced by the key."""
    values: list[tuple[str, Any]] = [("", data)]
    parts = path.split("/")
    for i, part in enumerate(parts):
        nxt = []
        for where, v in values:
            here = f"{where}/{part}" if where else part
            if part == "*":
                if isinstance(v, dict):
                    nxt.extend((f"{where}/{k}" if where else k, v[k]) for k in sorted(v, key=_sort_key))
                continue
            if isinstance(v, dict) and part in v:
                nxt.append((here, v[part]))
            elif isinstance(v, list) and part.isdigit() and int(part) < len(v):
                nxt.append((here, v[int(part)]))
            elif i == len(parts) - 1 and default is not _MISSING and isinstance(v, dict):
                nxt.append((here, default))
        values = nxt
    return values


def terms_present(printed: list[list[Any]], ours: list[list[Any]]) -> int:
    """How many printed (sign, monomial) terms occur in our polynomial with that sign,
    after fixing the global sign that matches most terms (a polynomial is defined up to sign)."""
    coeff = {tuple(sorted((k, v) for k, v in mono.items())): c for c, mono in ours}

    def hits(s: int) -> int:
        n = 0
        for sign, mono in printed:
            c = coeff.get(tuple(sorted(mono.items())))
            if c is not None and (c > 0) == ((sign == "+") == (s > 0)):
                n += 1
        return n
    return max(hits(1), hits(-1))


def load_notes(name: str) -> dict[str, Any]:
    path = NOTES_DIR / f"{name}.json"
    if not path.exists():
        return {"cells": {}, "findings": {}}
    return json.loads(path.read_text())
