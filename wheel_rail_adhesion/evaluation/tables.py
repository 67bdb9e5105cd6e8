"""The matrix's outputs: matrix.csv, matrix.md (the table), summary.md, matrix.png.

Rows are the dicts of :func:`~wheel_rail_adhesion.evaluation.execute.run_scenario`, in matrix
order. Percentages in the table are of the true limit (error), of the estimates (coverage,
refuted) and of the published limit (sigma); follow times in s ("never": the limit did not
stay within 5 % of the new truth before the end).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from wheel_rail_adhesion.evaluation.metrics import (
    COVERAGE_MIN,
    GAUSSIAN_OVERCLAIM,
    MEDIAN_ERROR_MAX,
    REFUTED_MAX,
    SHARPNESS_CLEAN_MAX,
    SHARPNESS_MAX,
    Z_SPREAD_RANGE,
)

CSV_NAME = "matrix.csv"
TABLE_NAME = "matrix.md"
SUMMARY_NAME = "summary.md"
FIGURE_NAME = "matrix.png"

Row = Mapping[str, Any]


def write_outputs(
    rows: Sequence[Row], out: Path, *, title: str, provenance: str = ""
) -> dict[str, Path]:
    """Write the four files into ``out`` (created); their paths by kind. ``provenance``
    (which code ran) goes under the title of both markdown files."""
    out.mkdir(parents=True, exist_ok=True)
    paths = {
        "csv": out / CSV_NAME,
        "table": out / TABLE_NAME,
        "summary": out / SUMMARY_NAME,
        "figure": out / FIGURE_NAME,
    }
    write_csv(rows, paths["csv"])
    table = table_markdown(rows, title=title, provenance=provenance)
    paths["table"].write_text(table, encoding="utf-8")
    summary = summary_markdown(rows, title=title, provenance=provenance)
    paths["summary"].write_text(summary, encoding="utf-8")
    write_figure(rows, paths["figure"], title=title)
    return paths


def write_csv(rows: Sequence[Row], path: Path) -> None:
    """Every field of every row (columns in the first row's order)."""
    if not rows:
        path.write_text("", encoding="utf-8")
        return
    with path.open("w", newline="", encoding="utf-8") as out:
        writer = csv.DictWriter(out, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def _pct(x: float, digits: int = 1) -> str:
    return "n/a" if not math.isfinite(x) else f"{100.0 * x:.{digits}f} %"


def _num(x: float, digits: int = 2) -> str:
    return "n/a" if not math.isfinite(x) else f"{x:.{digits}f}"


def _follow(x: float) -> str:
    if math.isnan(x):
        return "-"
    return "never" if math.isinf(x) else f"{x:.1f} s"


COLUMNS = (
    "scenario",
    "clean",
    "error",
    "±2σ",
    "over-claimed",
    "refuted",
    "σ/limit",
    "z spread",
    "follow",
    "changes flagged",
    "verdict",
)


FLOOR_COLUMNS = ("floor", "σ floor")
"""Columns of the information floor and the sigma floor, in the table when the matrix ran
with twins."""


def _floor(row: Row) -> float:
    return float(row.get("information_floor", math.nan))


def _sigma_floor(row: Row) -> float:
    return float(row.get("sigma_floor", math.nan))


def _has_floor(rows: Sequence[Row]) -> bool:
    return any(math.isfinite(_floor(r)) for r in rows)


def table_markdown(rows: Sequence[Row], *, title: str, provenance: str = "") -> str:
    """The per-scenario table with the acceptance in its header (and the information
    floor beside the error where twins were searched)."""
    floors = _has_floor(rows)
    columns: tuple[str, ...] = COLUMNS
    if floors:  # each floor beside the figure it bounds: the error's, the sigma's
        columns = (*COLUMNS[:3], FLOOR_COLUMNS[0], *COLUMNS[3:7], FLOOR_COLUMNS[1], *COLUMNS[7:])
    lines = [
        f"# {title}",
        "",
        *([provenance, ""] if provenance else []),
        _acceptance_text() + (" " + _floor_text() if floors else ""),
        "",
        "| " + " | ".join(columns) + " |",
        "|" + "---|" * len(columns),
    ]
    for r in rows:
        verdict = "pass" if r["passed"] else f"**fail**: {r['failures']}"
        lines.append(
            "| "
            + " | ".join(
                (
                    f"`{r['name']}`",
                    "yes" if r["clean"] else "",
                    _pct(r["median_error"]),
                    *((_pct(_floor(r)),) if floors else ()),
                    _pct(r["coverage"], 0),
                    _pct(r["overclaimed"]),
                    _pct(r["refuted"]),
                    _pct(r["sharpness"]),
                    *((_pct(_sigma_floor(r)),) if floors else ()),
                    _num(r["z_spread"]),
                    _follow(r["follow_time"]),
                    str(r["surface_changes_flagged"]),
                    verdict,
                )
            )
            + " |"
        )
    return "\n".join(lines) + "\n"


def _acceptance_text() -> str:
    low, high = Z_SPREAD_RANGE
    return (
        "After the peak was first approached (true |s| > s_opt/2). Acceptance: trust - "
        f"truth inside ±2σ ≥ {COVERAGE_MIN:.0%}, median error ≤ {MEDIAN_ERROR_MAX:.0%}, "
        f"refuted limits (limit + 2σ below the adhesion transmitted) ≤ {REFUTED_MAX:.0%}; "
        f"sharpness - median σ ≤ {SHARPNESS_CLEAN_MAX:.0%} of the limit on clean runs (no "
        f"effect, noise ×1) and ≤ {SHARPNESS_MAX:.0%} on every run, spread of error/σ in "
        f"[{low}, {high}] on clean runs. Over-claimed (reported, not judged): share of "
        "estimates whose lower edge, limit - 2σ, lies above the true limit (a WSP braking "
        f"there asks more than the rails have; a calibrated sigma: {GAUSSIAN_OVERCLAIM:.1%}). "
        "Follow: time after a surface change until the limit stays within 5 % of the new "
        "truth; changes flagged: surface changes the estimator reported."
    )


def _floor_text() -> str:
    return (
        "Floor: the median over the scored estimates of the error no estimator can avoid on "
        "the run or a twin, a surface its readings cannot tell from the run's (chi² within "
        "1 where the readings fall); σ floor: the smallest σ/limit whose ±2σ holds the "
        "run's peak and its extreme twins'; '-' for runs with effects (not searched)."
    )


def _floor_line(rows: Sequence[Row]) -> str:
    """Which failures of the error target the readings themselves force (information
    floor above the target) and which the estimator leaves."""
    searched = [r for r in rows if math.isfinite(_floor(r))]
    forced = [r for r in searched if _floor(r) > MEDIAN_ERROR_MAX]
    missed = [r for r in searched if r["median_error"] > MEDIAN_ERROR_MAX]
    left = [r for r in missed if _floor(r) <= MEDIAN_ERROR_MAX]
    names = ", ".join(f"`{r['name'].split('-')[0]}` {_pct(_floor(r))}" for r in forced)
    wide = [r for r in searched if _sigma_floor(r) > SHARPNESS_MAX]
    wide_names = ", ".join(f"`{r['name'].split('-')[0]}` {_pct(_sigma_floor(r))}" for r in wide)
    return (
        f"Information floor (twins searched on {len(searched)} runs without effects): "
        f"{len(forced)} runs where no estimator can be sure of the {MEDIAN_ERROR_MAX:.0%} "
        f"error target ({names or 'none'}); of the {len(missed)} of these runs missing it, "
        f"{len(left)} miss it with a floor below the target (the estimator's share). "
        f"Runs whose twins no ±2σ band within the {SHARPNESS_MAX:.0%} sharpness bound "
        f"holds: {len(wide)} ({wide_names or 'none'})."
    )


def _share(rows: Sequence[Row], key: str) -> str:
    n = sum(bool(r[key]) for r in rows)
    return f"{n}/{len(rows)}"


def _median(values: list[float]) -> float:
    finite = sorted(v for v in values if math.isfinite(v))
    if not finite:
        return float("nan")
    mid = len(finite) // 2
    return finite[mid] if len(finite) % 2 else 0.5 * (finite[mid - 1] + finite[mid])


def _overclaim_line(rows: Sequence[Row]) -> str:
    """The unsafe side of the coverage: runs whose lower edge (limit - 2σ) lies above the
    true limit more often than a calibrated sigma's, and the worst run."""
    scored = [r for r in rows if math.isfinite(r["overclaimed"])]
    if not scored:
        return "Over-claimed: no run scored."
    over = [r for r in scored if r["overclaimed"] > GAUSSIAN_OVERCLAIM]
    worst = max(scored, key=lambda r: r["overclaimed"])
    return (
        f"Over-claimed (limit - 2σ above the true limit) more often than a calibrated "
        f"sigma's {GAUSSIAN_OVERCLAIM:.1%}: {len(over)} of {len(scored)} runs; the worst "
        f"`{worst['name']}`, {_pct(worst['overclaimed'])} of its estimates."
    )


def summary_markdown(rows: Sequence[Row], *, title: str, provenance: str = "") -> str:
    """A short summary (what the README carries): pass counts, medians, the failures by
    group."""
    clean = [r for r in rows if r["clean"]]
    lines = [
        f"## {title}",
        "",
        f"{len(rows)} simulated runs ({len(clean)} clean), default estimator, no model.yaml."
        + (f" {provenance}" if provenance else ""),
        "",
        "| runs | pass all | trust | sharp | median error | median ±2σ coverage | median σ/limit |",
        "|---|---|---|---|---|---|---|",
    ]
    groups: list[tuple[str, list[Row]]] = [("all", list(rows)), ("clean", clean)]
    for key in ("surface", "test", "direction", "slip_area_ratio", "noise", "part"):
        for value in dict.fromkeys(str(r[key]) for r in rows):
            groups.append((f"{key} = {value}", [r for r in rows if str(r[key]) == value]))
    effects = {str(r["effects"]): str(r["effects"]).split("+") for r in rows}
    groups.append(("no effect", [r for r in rows if r["effects"] == "none"]))
    for name in dict.fromkeys(e for names in effects.values() for e in names if e != "none"):
        with_it = [r for r in rows if name in effects[str(r["effects"])]]
        groups.append((f"with {name}", with_it))
    groups.append(("two effects", [r for r in rows if len(effects[str(r["effects"])]) == 2]))
    for label, group in groups:
        if not group:
            continue
        lines.append(
            f"| {label} ({len(group)}) | {_share(group, 'passed')} | "
            f"{_share(group, 'pass_trust')} | {_share(group, 'pass_sharp')} | "
            f"{_pct(_median([r['median_error'] for r in group]))} | "
            f"{_pct(_median([r['coverage'] for r in group]), 0)} | "
            f"{_pct(_median([r['sharpness'] for r in group]))} |"
        )
    failing = [r for r in rows if not r["passed"]]
    lines += ["", f"Failing runs: {len(failing)} of {len(rows)}."]
    reasons: dict[str, int] = {}
    for r in failing:
        for reason in str(r["failures"]).split():
            reasons[reason] = reasons.get(reason, 0) + 1
    if reasons:
        lines.append(
            "Failed criteria: " + ", ".join(f"{k} {v}" for k, v in sorted(reasons.items())) + "."
        )
    lines.append(_overclaim_line(rows))
    if _has_floor(rows):
        lines.append(_floor_line(rows))
    return "\n".join(lines) + "\n"


def write_figure(rows: Sequence[Row], path: Path, *, title: str) -> None:
    """Median error, coverage and sigma/limit per scenario, the thresholds drawn in."""
    from matplotlib.figure import Figure  # no pyplot: no global backend, nothing to close

    n = max(len(rows), 1)
    x = list(range(len(rows)))
    colours = ["tab:green" if r["passed"] else "tab:red" for r in rows]
    fig = Figure(figsize=(max(8.0, 0.16 * n + 3.0), 9.0))
    axes = fig.subplots(3, 1, sharex=True)
    panels = (
        ("median_error", "median |error| / limit [%]", MEDIAN_ERROR_MAX, None),
        ("coverage", "truth inside ±2σ [%]", COVERAGE_MIN, None),
        ("sharpness", "median σ / limit [%]", SHARPNESS_MAX, SHARPNESS_CLEAN_MAX),
    )
    for ax, (key, label, line, clean_line) in zip(axes, panels, strict=True):
        values = [100.0 * r[key] if math.isfinite(r[key]) else 0.0 for r in rows]
        ax.bar(x, values, color=colours, width=0.8)
        ax.axhline(100.0 * line, color="k", lw=0.8, ls="--")
        if clean_line is not None:
            ax.axhline(100.0 * clean_line, color="k", lw=0.8, ls=":")
        ax.set_ylabel(label)
        if key == "median_error":
            ax.set_yscale("symlog", linthresh=1.0)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_title(f"{title}: green pass, red fail; dashed: acceptance")
    axes[-1].set_xticks(x)
    axes[-1].set_xticklabels([str(r["name"]).split("-")[0] for r in rows], rotation=90, fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
