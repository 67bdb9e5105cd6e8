"""Benchmark of ``wheel-rail-adhesion tune``: tuning throughput in recordings x candidates
per minute, with 1 and 2 workers, locally (process pool; 1 worker runs in-process) and on
a Dask ``LocalCluster`` (one worker process per worker, one thread each).

The workload is one batch (``rounds`` 0): the start and ``--candidates`` Sobol candidates
on the three bundled recordings, each configuration into a fresh output folder (no
cache). Timed: the task runs (``evaluations.seconds``: worker start-up of the pool
included, the Dask cluster's start-up not) and the whole ``tune`` call. The figures and
the scaling (throughput / throughput with 1 worker) are reported; judged: every
configuration evaluates the same number of tasks and writes the same tuned.yaml (the
runners must not change the result). Exits 1 when they differ.

    .venv/bin/python benchmarks/bench_tune.py [--candidates N] [--workers 1 2]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from contextlib import AbstractContextManager, nullcontext
from pathlib import Path
from typing import Any

from wheel_rail_adhesion.tuning.tune import tune

BAGS = Path(__file__).resolve().parent.parent / "bags"
RECORDINGS = ("rig_dry_120kmh", "rig_wet_200kmh", "rig_dry_to_wet_160kmh")


def _cluster(kind: str, workers: int) -> AbstractContextManager[Any]:
    if kind == "local":
        return nullcontext(None)
    from distributed import LocalCluster

    return LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
    )


def run(kind: str, workers: int, candidates: int, out: Path) -> dict[str, Any]:
    """One tune of the workload; its timings and tuned.yaml."""
    started = time.perf_counter()
    with _cluster(kind, workers) as cluster:
        cluster_seconds = time.perf_counter() - started
        started = time.perf_counter()
        result = tune(
            [BAGS / name for name in RECORDINGS],
            out_dir=out,
            candidates=candidates,
            rounds=0,
            seed=0,
            workers=workers,
            progress=False,
            scheduler=None if cluster is None else cluster.scheduler_address,
        )
        total = time.perf_counter() - started
    ev = result.report["evaluations"]
    return {
        "kind": kind,
        "workers": workers,
        "tasks": ev["evaluated"],
        "seconds": ev["seconds"],
        "total": total,
        "cluster": cluster_seconds,
        "per_minute": 60.0 * ev["evaluated"] / ev["seconds"],
        "tuned": result.tuned_yaml.read_bytes(),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--candidates",
        type=int,
        default=7,
        help="Sobol candidates besides the start (default 7: 8 x 3 tasks)",
    )
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--no-dask", action="store_true", help="local runs only")
    args = parser.parse_args(argv)
    kinds = ["local"] if args.no_dask else ["local", "dask"]
    if "dask" in kinds:
        try:
            import distributed  # noqa: F401
        except ImportError:
            print("distributed not installed: local runs only", file=sys.stderr)
            kinds = ["local"]
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_tune_") as tmp:
        for kind in kinds:
            for workers in args.workers:
                rows.append(run(kind, workers, args.candidates, Path(tmp) / f"{kind}_{workers}"))
    print(
        f"tuning throughput: {len(RECORDINGS)} recordings x {args.candidates + 1} "
        f"candidates, 1 batch; {os.cpu_count()} CPU(s)"
    )
    print(
        f"{'runner':8s} {'workers':>7s} {'tasks':>6s} {'runs [s]':>9s} "
        f"{'tasks/min':>10s} {'scaling':>8s} {'tune [s]':>9s} {'cluster up [s]':>15s}"
    )
    for row in rows:
        first = next(r for r in rows if r["kind"] == row["kind"])
        cluster = f"{row['cluster']:15.1f}" if row["kind"] == "dask" else f"{'-':>15s}"
        print(
            f"{row['kind']:8s} {row['workers']:7d} {row['tasks']:6d} {row['seconds']:9.1f} "
            f"{row['per_minute']:10.0f} {row['per_minute'] / first['per_minute']:7.2f}x "
            f"{row['total']:9.1f} {cluster}"
        )
    same = all(r["tuned"] == rows[0]["tuned"] for r in rows)
    tasks = all(r["tasks"] == rows[0]["tasks"] for r in rows)
    print(f"same tuned.yaml from every runner: {'yes' if same else 'NO'}  (target: yes)")
    print(f"same tasks from every runner: {'yes' if tasks else 'NO'}  (target: yes)")
    return 0 if same and tasks else 1


if __name__ == "__main__":
    sys.exit(main())
