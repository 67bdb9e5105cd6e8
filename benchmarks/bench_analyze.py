"""Benchmark of ``wheel-rail-adhesion analyze``: the whole command's wall clock on a 30 s
simulated recording (a wet sweep with cleaning and a worn wheel: two effects, so two
rounds of the forward selection, the delay search and the truth check all run), best of
3 runs, each in a fresh interpreter (imports included, as a user sees it). The machine's
load is reported beside it (the wall clock grows with the other processes on the cores).
Exits 1 when the best run takes longer than the target.

    .venv/bin/python benchmarks/bench_analyze.py [--runs 3] [--target 4.0]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import machine_line

from wheel_rail_adhesion.sim.simulate import simulate_to_bag

TARGET = 4.0
"""Wall clock the analysis of a 30 s recording must stay under [s] (issue 13)."""
OVERRIDES = {
    "effects.creepage_offset.enabled": True,
    "effects.creepage_offset.radius_error": 0.0026,
}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--target", type=float, default=TARGET)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        bag = simulate_to_bag("sweep_with_cleaning", Path(tmp) / "rec", overrides=OVERRIDES)
        times = []
        for i in range(args.runs):
            started = time.perf_counter()
            subprocess.run(
                [
                    sys.executable,
                    "-m",
                    "wheel_rail_adhesion",
                    "analyze",
                    str(bag),
                    "--out",
                    str(Path(tmp) / f"an{i}"),
                ],
                check=True,
                stdout=subprocess.DEVNULL,
            )
            times.append(time.perf_counter() - started)
    best = min(times)
    print(machine_line())
    print(
        f"analyze of a 30 s recording: best {best:.2f} s of {args.runs} "
        f"({', '.join(f'{t:.2f}' for t in times)}); target {args.target:.1f} s"
    )
    if best > args.target:
        print(f"MISS: {best:.2f} s > {args.target:.1f} s", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
