"""Command line: `avdriver {reproduce,bench} ...` (`--help` on each)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import REPO_ROOT
from .errors import DriverError
from .reproduce import PAPERS, PROFILES


def _reproduce(args: argparse.Namespace) -> int:
    from .reproduce import reproduce
    summary = reproduce(args.paper, args.profile, Path(args.out), args.timeout, " ".join(sys.argv))
    bad = sum(c["✗"] for c in summary.values())
    print(f"wrote {args.out}: {sum(c['✓'] for c in summary.values())} ✓, {bad} ✗")
    return 0


def _bench(args: argparse.Namespace) -> int:
    from .bench import bench
    bench(args.paper, repeats=args.repeats, timeout=args.timeout)
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="avdriver", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("reproduce", help="recompute a paper's tables and write tables/reproduced/",
                       description="Recompute every table of a paper with the M2 packages, compare "
                                   "cell by cell with tables/paper/, write Markdown reports.")
    r.add_argument("--paper", choices=sorted(PAPERS), default="dv", help="which paper (default: dv)")
    r.add_argument("--profile", choices=sorted(PROFILES), default="quick", help="quick (default) or full")
    r.add_argument("--out", default=str(REPO_ROOT / "tables" / "reproduced"), help="output folder")
    r.add_argument("--timeout", type=float, default=3600.0, help="wall-clock limit for the M2 job, seconds")
    r.set_defaults(func=_reproduce)
    b = sub.add_parser("bench", help="time the packages' strategies against plain elimination",
                       description="Time each table row by the package's strategy and by plain "
                                   "elimination in the same run; print ratios.")
    b.add_argument("--paper", choices=sorted(PAPERS), default="dv")
    b.add_argument("--repeats", type=int, default=3, help="repetitions per timing; the minimum is reported")
    b.add_argument("--timeout", type=float, default=3600.0)
    b.set_defaults(func=_bench)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except DriverError as exc:
        print(f"avdriver: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("avdriver: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
