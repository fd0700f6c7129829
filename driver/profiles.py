"""The reproduction profiles (quick, full) and small helpers every paper's sweeps share."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .errors import DriverError


@dataclass(frozen=True)
class Profile:
    name: str
    seeds: tuple[int, ...]
    eliminate: bool
    description: str


PROFILES: dict[str, Profile] = {
    "quick": Profile("quick", (1, 2), True,
                     "every table row once (deterministic), random examples for 2 seeds; about 20 minutes "
                     "per paper on 2 cores"),
    "full": Profile("full", tuple(range(1, 11)), True,
                    "every table row once, random examples for 10 seeds, every cell"),
}


def get_profile(name: str) -> Profile:
    if name not in PROFILES:
        raise DriverError(f"unknown profile {name!r}; expected one of {', '.join(PROFILES)}")
    return PROFILES[name]


def seed_ranges(seeds: Any) -> str:
    """Seeds as runs: [1, 2, 3, 5, 7, 8] -> "1-3, 5, 7-8" (anything else as given)."""
    if not isinstance(seeds, list) or not all(isinstance(x, int) for x in seeds):
        return str(seeds)
    runs: list[list[int]] = []
    for x in sorted(set(seeds)):
        if runs and x == runs[-1][1] + 1:
            runs[-1][1] = x
        else:
            runs.append([x, x])
    return ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in runs)
