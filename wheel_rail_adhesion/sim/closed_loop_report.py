"""The wheel-slide-protection demo's report: every scenario with every controller, as
``controllers.json`` (issue #16's schema), the figure ``controllers.png`` and a table.

``controllers.json``::

    {"runs": [{"scenario": str,
               "controllers": {"estimator_guided" | "fixed_creepage" | "oracle":
                   {"adhesion_utilisation": float, "stopping_distance_m": float,
                    "max_creepage": float, "wheel_lock": bool}}}]}

with the metrics of :func:`~wheel_rail_adhesion.sim.closed_loop.loop_metrics`.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from wheel_rail_adhesion.sim.closed_loop import (
    CONTROLLERS,
    DEMO_SCENARIOS,
    ESTIMATOR_GUIDED,
    FIXED_CREEPAGE,
    ORACLE,
    LoopRun,
    LoopScenario,
    run_loop,
)

JSON_NAME = "controllers.json"
FIGURE_NAME = "controllers.png"


def run_demo(
    scenarios: Sequence[LoopScenario] = DEMO_SCENARIOS,
    *,
    progress: Callable[[LoopRun], None] | None = None,
) -> list[LoopRun]:
    """Every scenario with every controller of :data:`CONTROLLERS`, in that order."""
    runs = []
    for scenario in scenarios:
        for controller in CONTROLLERS:
            run = run_loop(scenario, controller)
            runs.append(run)
            if progress is not None:
                progress(run)
    return runs


def report(runs: Sequence[LoopRun]) -> dict[str, Any]:
    """The ``controllers.json`` document of ``runs``."""
    by_scenario: dict[str, dict[str, Any]] = {}
    for run in runs:
        entry = by_scenario.setdefault(run.scenario, {})
        metrics = asdict(run.metrics)
        metrics["wheel_lock"] = bool(metrics["wheel_lock"])
        entry[run.controller] = {k: metrics[k] for k in _FIELDS}
    return {
        "runs": [
            {"scenario": name, "controllers": controllers}
            for name, controllers in by_scenario.items()
        ]
    }


_FIELDS = ("adhesion_utilisation", "stopping_distance_m", "max_creepage", "wheel_lock")


def acceptance(document: dict[str, Any]) -> list[str]:
    """What issue #16's acceptance finds wrong in ``document`` (empty: all met): per run,
    estimator-guided utilisation >= 0.95, >= 0.03 above fixed-creepage, within 3 % of the
    oracle, no wheel lock."""
    failures = []
    for run in document["runs"]:
        c = run["controllers"]
        guided = c[ESTIMATOR_GUIDED]["adhesion_utilisation"]
        fixed = c[FIXED_CREEPAGE]["adhesion_utilisation"]
        oracle = c[ORACLE]["adhesion_utilisation"]
        name = run["scenario"]
        if guided < 0.95:
            failures.append(f"{name}: utilisation {guided:.3f} < 0.95")
        if guided - fixed < 0.03:
            failures.append(f"{name}: {guided - fixed:+.3f} over fixed creepage (< 0.03)")
        if guided < 0.97 * oracle:
            failures.append(f"{name}: {guided / oracle - 1.0:+.1%} from the oracle (> 3 %)")
        if c[ESTIMATOR_GUIDED]["wheel_lock"]:
            failures.append(f"{name}: wheel lock")
    return failures


def table(document: dict[str, Any]) -> str:
    """A Markdown table of ``document``: one row per scenario and controller."""
    lines = [
        "| scenario | controller | utilisation | distance [m] | max creepage | wheel lock |",
        "|---|---|---|---|---|---|",
    ]
    for run in document["runs"]:
        for controller, m in run["controllers"].items():
            lines.append(
                f"| {run['scenario']} | {controller} | {m['adhesion_utilisation']:.3f} | "
                f"{m['stopping_distance_m']:.0f} | {m['max_creepage']:.3f} | "
                f"{'yes' if m['wheel_lock'] else 'no'} |"
            )
    return "\n".join(lines)


def write_report(runs: Sequence[LoopRun], out: str | Path) -> dict[str, Path]:
    """Write ``controllers.json`` and ``controllers.png`` into ``out`` (created)."""
    target = Path(out)
    target.mkdir(parents=True, exist_ok=True)
    json_path, figure_path = target / JSON_NAME, target / FIGURE_NAME
    json_path.write_text(json.dumps(report(runs), indent=2) + "\n", encoding="utf-8")
    write_figure(runs, figure_path)
    return {"json": json_path, "figure": figure_path}


def write_figure(runs: Sequence[LoopRun], path: Path) -> None:
    """Per scenario (rows): creepage |s| with the true optimum, and adhesion |mu| with the
    true limit mu_max and the estimated limit, over time per controller (columns)."""
    from matplotlib.figure import Figure  # no pyplot: no global backend, nothing to close

    scenarios = list(dict.fromkeys(run.scenario for run in runs))
    fig = Figure(figsize=(15, 4.2 * len(scenarios)))
    axes = fig.subplots(2 * len(scenarios), len(CONTROLLERS), squeeze=False)
    for run in runs:
        row, col = 2 * scenarios.index(run.scenario), CONTROLLERS.index(run.controller)
        tr = run.trace
        ax = axes[row][col]
        ax.plot(tr["t"], abs(tr["s"]), lw=0.8, label="|s| true")
        ax.plot(tr["t"], tr["target"], lw=0.8, label="target (measured frame)")
        ax.plot(tr["t"], tr["s_opt"], lw=0.8, ls="--", label="true s_opt")
        if run.controller == ESTIMATOR_GUIDED:
            ax.plot(tr["t"], tr["estimate_s_opt"], lw=0.6, alpha=0.7, label="estimated s_opt")
        ax.set_ylim(0.0, max(0.12, 1.2 * float(tr["s_opt"].max())))
        m = run.metrics
        ax.set_title(
            f"{run.scenario} - {run.controller}: utilisation {m.adhesion_utilisation:.3f}",
            fontsize=9,
        )
        ax.set_ylabel("creepage [-]")
        ax.legend(fontsize=6, loc="upper left")
        ax = axes[row + 1][col]
        ax.plot(tr["t"], tr["mu"], lw=0.8, label="|mu| transmitted")
        ax.plot(tr["t"], tr["mu_max"], lw=0.8, label="true limit mu_max")
        if run.controller == ESTIMATOR_GUIDED:
            ax.plot(tr["t"], tr["estimate_limit"], lw=0.6, alpha=0.7, label="estimated limit")
        ax.fill_between(tr["t"], 0.0, tr["h"] * 0.05, color="tab:blue", alpha=0.2, label="wet")
        ax.set_ylim(0.0, 0.65)
        ax.set_ylabel("adhesion [-]")
        ax.set_xlabel("t [s]")
        ax.legend(fontsize=6, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
