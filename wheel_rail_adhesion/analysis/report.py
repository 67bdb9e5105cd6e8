"""``wheel-rail-adhesion analyze``: run the analyser on a recording and write its report.

Writes into the output folder: ``report.json`` (chosen effect, its parameters, errors
before/after in-sample and held-out, every candidate's score), ``residuals.csv``,
``model.yaml`` (a params file with the chosen effect that ``replay --params`` and the node
accept), ``report.md`` and two plots: residuals against each candidate's driver before
and after, and the adhesion–creepage curves.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import numpy as np

from wheel_rail_adhesion.analysis.fit import (
    Analysis,
    CandidateScore,
    Fit,
    MeasuredSeries,
    analyze_samples,
)
from wheel_rail_adhesion.bag.reader import open_recording
from wheel_rail_adhesion.bag.truth import Truth, truth_beside
from wheel_rail_adhesion.config.loading import load_configuration
from wheel_rail_adhesion.config.rig_sheet import params_file_text
from wheel_rail_adhesion.errors import UsageError
from wheel_rail_adhesion.estimation.estimator import PRIOR_PREFIX
from wheel_rail_adhesion.physics.effects import EFFECTS

MODEL_PRIOR_SPREAD = 0.3
"""Prior std of the unbounded parameters in model.yaml [-]: the analysis has fitted them,
the online filter still follows changes of surface."""


def run_analysis(
    bag: Path, *, params: Path | None = None, law: str | None = None, out_dir: Path
) -> Analysis:
    """Analyse recording ``bag`` and write the report files into ``out_dir``."""
    recording = open_recording(bag)
    rig, config = load_configuration(Path(bag), params, law)  # as the node and replay do
    law = config.friction_law
    if law == "auto":
        raise UsageError("analyze fits one law; choose one with --law (e.g. polach_exponential)")
    samples = list(recording.samples())
    analysis = analyze_samples(samples, rig, law=law, config=config)
    truth = truth_beside(bag)
    write_report(analysis, out_dir, params=rig.to_params() | config.to_params(), truth=truth)
    return analysis


def _score_dict(score: CandidateScore) -> dict[str, Any]:
    return {
        "cv_rmse": score.cv_rmse,
        "rmse": score.rmse,
        "bic": score.bic,
        "parameters": score.parameters,
    }


def _predictions(analysis: Analysis) -> tuple[MeasuredSeries, np.ndarray, np.ndarray]:
    """Series of the chosen model (a sensor delay re-measures) and the before/after
    predictions on it."""
    chosen = analysis.chosen
    series = chosen.series or analysis.base.series
    assert series is not None and chosen.fit is not None
    return series, analysis.base_prediction(series), chosen.fit.prediction


def write_report(
    analysis: Analysis, out_dir: Path, *, params: dict[str, Any], truth: Truth | None = None
) -> None:
    """Write report.json, residuals.csv, model.yaml, report.md and the plots."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    series, before, after = _predictions(analysis)
    chosen = analysis.chosen
    effect_parameters = dict(chosen.parameters)
    if analysis.effect in EFFECTS:  # and the values it took from the recording
        effect_parameters |= EFFECTS[analysis.effect].fixed_values(series.drivers())
    report: dict[str, Any] = {
        "effect": analysis.effect,
        "effect_parameters": effect_parameters,
        "friction_law": analysis.law,
        "law_parameters_before": analysis.curve.as_dict(_fit(analysis.base).law_u),
        "law_parameters_after": analysis.curve.as_dict(_fit(chosen).law_u),
        "rmse_before": analysis.base.rmse,
        "rmse_after": chosen.rmse,
        "cv_rmse_before": analysis.base.cv_rmse,
        "cv_rmse_after": chosen.cv_rmse,
        "bic_before": analysis.base.bic,
        "bic_after": chosen.bic,
        "measurements": len(series),
        "candidates": {"none": _score_dict(analysis.base)}
        | {name: _score_dict(s) for name, s in analysis.candidates.items()},
    }
    if truth is not None:
        true_mu = truth.at(series.t, "mu")
        report["truth_rmse_before"] = float(np.sqrt(np.mean((before - true_mu) ** 2)))
        report["truth_rmse_after"] = float(np.sqrt(np.mean((after - true_mu) ** 2)))
    (out_dir / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    _write_residuals(out_dir / "residuals.csv", series, before, after)
    _write_model(out_dir / "model.yaml", params, analysis, effect_parameters)
    _write_markdown(out_dir / "report.md", report)
    _plot(out_dir, analysis, series, before, after)


def _fit(score: CandidateScore) -> Fit:
    assert score.fit is not None
    return score.fit


def _write_residuals(
    path: Path, series: MeasuredSeries, before: np.ndarray, after: np.ndarray
) -> None:
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["t", "creepage", "adhesion_measured", "adhesion_before", "adhesion_after"])
        for row in zip(series.t, series.creepage, series.adhesion, before, after, strict=True):
            writer.writerow([f"{row[0]:.6f}", *(f"{v:.6g}" for v in row[1:])])


def _write_model(
    path: Path, params: dict[str, Any], analysis: Analysis, effect_parameters: dict[str, float]
) -> None:
    values = dict(params) | {"friction_law": analysis.law, "effect": analysis.effect}
    values |= {k: float(v) for k, v in effect_parameters.items()}
    # the fitted curve as the online filter's prior: k_S/k_A as the fixed ratio (the
    # online filter ties them), the law parameters and k_A as prior centres
    law = analysis.curve.as_dict(_fit(analysis.chosen).law_u)
    values["slip_area_ratio"] = min(max(law["k_S"] / law["k_A"], 0.02), 1.0)
    values |= {f"{PRIOR_PREFIX}{k}": v for k, v in law.items() if k != "k_S"}
    values["prior_spread"] = MODEL_PRIOR_SPREAD
    comment = (
        f"written by wheel-rail-adhesion analyze: {analysis.law} with effect {analysis.effect}"
    )
    path.write_text(params_file_text(values, comments=[comment]), encoding="utf-8")


def _write_markdown(path: Path, report: dict[str, Any]) -> None:
    lines = [
        "# Model analysis",
        "",
        f"Friction law: `{report['friction_law']}`. Chosen effect: **{report['effect']}**.",
        "",
        "| model | held-out RMSE | in-sample RMSE | BIC |",
        "|---|---|---|---|",
    ]
    for name, s in report["candidates"].items():
        lines.append(f"| {name} | {s['cv_rmse']:.5f} | {s['rmse']:.5f} | {s['bic']:.1f} |")
    lines += [
        "",
        f"RMSE before {report['rmse_before']:.5f}, after {report['rmse_after']:.5f}; "
        f"held-out before {report['cv_rmse_before']:.5f}, "
        f"after {report['cv_rmse_after']:.5f} (adhesion coefficient).",
        "",
        "![residuals](residuals.png)",
        "",
        "![curves](curves.png)",
        "",
    ]
    path.write_text("\n".join(lines))


def _plot(
    out_dir: Path, analysis: Analysis, series: MeasuredSeries, before: np.ndarray, after: np.ndarray
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [n for n in analysis.candidates if n in EFFECTS]
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 2.4 * len(names)), squeeze=False)
    for ax, name in zip(axes[:, 0], names, strict=True):
        score = analysis.candidates[name]
        s = score.series or series
        driver = EFFECTS[name].driver_signal(s.drivers())
        base = analysis.base_prediction(s)
        ax.plot(driver, s.adhesion - base, ".", ms=2, label="base model")
        assert score.fit is not None
        ax.plot(driver, s.adhesion - score.fit.prediction, ".", ms=2, label=f"with {name}")
        ax.set_xlabel(EFFECTS[name].driver)
        ax.set_ylabel("residual [-]")
        ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    fig.savefig(out_dir / "residuals.png", dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(series.creepage, series.adhesion, ".", ms=2, color="0.6", label="measured")
    order = np.argsort(series.t)
    ax.plot(series.creepage[order], before[order], "-", lw=1, label="base model")
    ax.plot(series.creepage[order], after[order], "-", lw=1, label=f"with {analysis.effect}")
    ax.set_xscale("symlog", linthresh=1e-3)
    ax.set_xlabel("creepage s [-]")
    ax.set_ylabel("adhesion coefficient mu [-]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out_dir / "curves.png", dpi=110)
    plt.close(fig)


def summary_line(analysis: Analysis, out_dir: Path) -> str:
    """One line for the terminal: the effect and the held-out error before and after."""
    return (
        f"effect: {analysis.effect}  held-out RMSE {analysis.base.cv_rmse:.5f} -> "
        f"{analysis.chosen.cv_rmse:.5f}  (report: {Path(out_dir) / 'report.md'})"
    )
