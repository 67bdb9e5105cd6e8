"""Run the scenario matrix and write its outputs; the work of ``wheel-rail-adhesion evaluate``.

Each run (:func:`~wheel_rail_adhesion.evaluation.execute.run_scenario`) is one task for the
tuner's job runners (:mod:`wheel_rail_adhesion.tuning.runners`): a local process pool of
``workers`` processes (1: in this process) or a Dask cluster (``scheduler`` address, or
Dask's ``scheduler-address`` config key). With Dask the workers need the package and, for
the simulation cache, the cache directory at the same path (a shared file system).

The simulations are kept in ``cache_dir`` (default ``DIR/simulations``): a second run after
an estimator change only re-estimates.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from wheel_rail_adhesion.errors import UsageError
from wheel_rail_adhesion.evaluation.execute import run_scenario, simulation_key
from wheel_rail_adhesion.evaluation.matrix import MatrixScenario, select
from wheel_rail_adhesion.evaluation.tables import write_outputs

CACHE_NAME = "simulations"


@dataclass(frozen=True)
class EvaluationResult:
    """Rows in matrix order, the files written, the runner used and the wall time [s]."""

    rows: list[dict[str, Any]]
    paths: dict[str, Path]
    runner: str
    seconds: float

    @property
    def passed(self) -> int:
        return sum(bool(r["passed"]) for r in self.rows)


def run_matrix(
    scenarios: Sequence[MatrixScenario],
    *,
    workers: int = 1,
    scheduler: str | None = None,
    cache_dir: Path | None = None,
    progress: bool = True,
    twins: bool = False,
) -> tuple[list[dict[str, Any]], str]:
    """The rows of ``scenarios`` (in their order) and the runner's description; ``twins``:
    with each run's information floor (:func:`~.execute.run_scenario`)."""
    from tqdm import tqdm

    from wheel_rail_adhesion.tuning.runners import (
        DaskRunner,
        LocalRunner,
        code_digest,
        scheduler_address,
    )

    address = scheduler_address(scheduler)
    runner: LocalRunner | DaskRunner = DaskRunner(address) if address else LocalRunner(workers)
    cache = None if cache_dir is None else str(cache_dir)
    arguments = [(s, cache, None, twins) for s in scenarios]
    code = code_digest()[:16] + ("-twins" if twins else "")
    keys = [f"evaluate-{s.name}-{simulation_key(s)[:16]}-{code}" for s in scenarios]
    rows: list[dict[str, Any] | None] = [None] * len(scenarios)
    with (
        runner,
        tqdm(
            total=len(scenarios),
            desc="evaluate",
            unit="run",
            file=sys.stderr,
            leave=False,
            disable=True if not progress else None,
        ) as bar,
    ):
        for i, row in runner.map(run_scenario, arguments, keys=keys):
            rows[i] = row
            bar.update()
    return [r for r in rows if r is not None], runner.description


def evaluate(
    out: Path,
    *,
    part: str = "all",
    subset: str = "full",
    contains: str | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    cache_dir: Path | None = None,
    progress: bool = True,
    twins: bool = False,
) -> EvaluationResult:
    """Select, run and report the matrix into ``out``; UsageError when nothing matches.
    ``twins``: with each run's information floor (slow: ~2-20 s a run)."""
    scenarios = select(part, subset, contains)
    if not scenarios:
        raise UsageError(f"no scenario of part {part!r}, subset {subset!r} contains {contains!r}")
    started = time.perf_counter()
    rows, runner = run_matrix(
        scenarios,
        workers=workers,
        scheduler=scheduler,
        cache_dir=out / CACHE_NAME if cache_dir is None else cache_dir,
        progress=progress,
        twins=twins,
    )
    title = f"Scenario matrix: part {part}, {subset} subset" + (
        f", names containing {contains!r}" if contains else ""
    )
    paths = write_outputs(rows, out, title=title, provenance=provenance())
    return EvaluationResult(rows, paths, runner, time.perf_counter() - started)


def provenance() -> str:
    """Which estimator ran: the hash of the package's sources (the tuner's code digest)
    and, in a git work tree, the commit and whether the package has uncommitted changes."""
    import subprocess

    from wheel_rail_adhesion.tuning.runners import code_digest

    text = f"Package sources sha256 {code_digest()[:12]}"
    package = Path(__file__).resolve().parents[1]
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=package,
            capture_output=True,
            text=True,
            check=True,
            timeout=10,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--", "."],
            cwd=package,
            capture_output=True,
            text=True,
            check=True,
            timeout=10,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return text + "."
    return text + f", git {head}" + (" with uncommitted changes." if dirty else ".")


def format_summary(result: EvaluationResult) -> str:
    """The terminal's lines: pass count and the files written."""
    n = len(result.rows)
    failing = [r["name"] for r in result.rows if not r["passed"]]
    lines = [
        f"{result.passed}/{n} scenarios pass ({result.runner}, {result.seconds:.0f} s)",
        *(f"  fail: {name}" for name in failing[:20]),
    ]
    if len(failing) > 20:
        lines.append(f"  ... and {len(failing) - 20} more")
    lines.append("wrote " + ", ".join(str(p) for p in result.paths.values()))
    return "\n".join(lines)
