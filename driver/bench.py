"""`avdriver bench`: the packages' strategies against plain elimination, as ratios."""

from __future__ import annotations

from .errors import DriverError
from .m2run import run_script

SCRIPTS = {"dv": "dv_bench.m2"}


def _ms(us: int) -> str:
    return f"{us / 1000:9.1f}"


def bench(paper: str, repeats: int = 3, timeout: float = 3600.0, log=print) -> dict:
    if paper not in SCRIPTS:
        raise DriverError(f"unknown paper {paper!r}; expected one of {', '.join(SCRIPTS)}")
    if repeats < 1:
        raise DriverError("--repeats must be at least 1")
    log(f"[{paper}] benchmarking with M2, minimum of {repeats} runs per timing ...")
    res = run_script(SCRIPTS[paper], {"repeats": repeats}, timeout=timeout)
    log(f"Macaulay2 {res['m2_version']}; times in ms (CPU), ratio = elimination / ours (> 1: ours is faster)")
    header = (f"{'row':28} {'Thm3.2':>9} {'elim+deg':>9} {'ratio':>6}   {'ideal':>9} {'elim':>9} {'ratio':>6}")
    log(header)
    log("-" * len(header))
    for r in res["rows"]:
        d_ratio = r["us_degree_eliminate"] / max(r["us_degree_theorem32"], 1)
        i_ratio = r["us_ideal_eliminate"] / max(r["us_ideal_fast"], 1)
        log(f"{r['descriptor']:28} {_ms(r['us_degree_theorem32'])} {_ms(r['us_degree_eliminate'])} {d_ratio:6.2f}"
            f"   {_ms(r['us_ideal_fast'])} {_ms(r['us_ideal_eliminate'])} {i_ratio:6.2f}")
    return res
