"""``wheel-rail-adhesion analyze``: run the analyser on a recording and write its report.

Writes into the output folder: ``report.json`` (the effects added in order, each with its
parameters, held-out RMSE and BIC; ``effect``, the first of them, for older readers; all
parameters; the stamping delays; the changes of surface; errors before/after in-sample and
held-out; every candidate's score in each round; with a truth.csv the limit error of the
online filter before and after), ``residuals.csv``, ``model.yaml`` (a params file with the
effects and delays that ``replay --params`` and the node accept), ``report.md`` and two
plots: residuals against each candidate's driver before and after, and the
adhesion–creepage curves.

The delays are relative: only the lags between channels are identifiable from these data,
and the vehicle speed's is pinned at 0.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from wheel_rail_adhesion.analysis.fit import Analysis, CandidateScore, Fit, MeasuredSeries
from wheel_rail_adhesion.analysis.selection import analyze_samples
from wheel_rail_adhesion.analysis.workers import start_workers, submit
from wheel_rail_adhesion.bag.reader import open_recording
from wheel_rail_adhesion.bag.truth import Truth, score_limits, truth_beside
from wheel_rail_adhesion.config.loading import load_configuration
from wheel_rail_adhesion.config.rig_sheet import RigParameters, load_params_file, params_file_text
from wheel_rail_adhesion.errors import UsageError
from wheel_rail_adhesion.estimation.estimator import (
    CHANNEL_DELAY_KEYS,
    PRIOR_PREFIX,
    AdhesionEstimate,
    AdhesionEstimator,
    EstimatorConfig,
)
from wheel_rail_adhesion.estimation.samples import Sample
from wheel_rail_adhesion.output_paths import claim_outputs
from wheel_rail_adhesion.physics.effects import EFFECTS

MODEL_PRIOR_SPREAD = 0.3
"""Prior std of the unbounded parameters in model.yaml [-]: the analysis has fitted them,
the online filter still follows changes of surface."""


REPORT_FILES = (
    "report.json",
    "report.md",
    "residuals.csv",
    "model.yaml",
    "residuals.png",
    "curves.png",
)
"""The files analyze writes into its output directory."""


def run_analysis(
    bag: Path,
    *,
    params: Path | None = None,
    law: str | None = None,
    out_dir: Path,
    workers: ProcessPoolExecutor | None = None,
) -> Analysis:
    """Analyse recording ``bag`` and write the report files into ``out_dir`` (replacing
    only what this tool wrote there: :func:`~wheel_rail_adhesion.output_paths.claim_outputs`).

    ``workers``: the pool that scores a round's candidates side by side and draws the
    plots (its start under way:
    :func:`~wheel_rail_adhesion.analysis.workers.start_workers`), the caller's to shut
    down. None starts one once the inputs are known good, shut down here at the end. With
    a truth.csv the online filter runs here, before and after, in the time this process
    would wait for the workers: while they import, and while they draw the plots."""
    recording = open_recording(bag)
    rig, config = load_configuration(Path(bag), params, law)  # as the node and replay do
    claim_outputs(out_dir, REPORT_FILES, inputs=(bag, params))
    law = config.friction_law
    if law == "auto":
        raise UsageError("analyze fits one law; choose one with --law (e.g. polach_exponential)")
    pool = workers or start_workers()
    try:
        samples = list(recording.samples())
        truth = truth_beside(bag)
        # the online filter before here while the workers import (the first fit waits
        # for them), and after while they draw the plots
        before = limit_figures(samples, rig, config, truth) if truth else None
        analysis = analyze_samples(samples, rig, law=law, config=config, executor=pool)
        values = rig.to_params() | config.to_params()
        write_report(analysis, out_dir, params=values, truth=truth)
        drawn = draw_plots(analysis, out_dir, executor=pool)
        if truth is not None:
            model = EstimatorConfig.from_params(load_params_file(Path(out_dir) / "model.yaml"))
            after = limit_figures(samples, rig, model, truth)
            report_path = Path(out_dir) / "report.json"
            report = json.loads(report_path.read_text())
            report["limit_before"], report["limit_after"] = before, after
            report_path.write_text(json.dumps(report, indent=2) + "\n")
        for figure in drawn:
            figure.result()
    finally:
        if workers is None:
            pool.shutdown(cancel_futures=True)
    return analysis


def limit_figures(
    samples: Sequence[Sample], rig: RigParameters, config: EstimatorConfig, truth: Truth
) -> dict[str, float]:
    """Median relative limit error [-] and +-2 sigma coverage [-] of the online filter
    with ``config`` over the excited part of the recording (truth.csv)."""
    estimator = AdhesionEstimator(rig, config)
    out = [o for s in samples for o in estimator.add(s)] + estimator.flush()
    scores = score_limits([o for o in out if isinstance(o, AdhesionEstimate)], truth)
    return {
        "median_error": scores.median_error_excited,
        "coverage": scores.coverage_excited,
        "overclaimed": scores.overclaimed_excited,
    }


def _score_dict(score: CandidateScore) -> dict[str, Any]:
    return {
        "cv_rmse": score.cv_rmse,
        "rmse": score.rmse,
        "bic": score.bic,
        "parameters": score.parameters,
    }


def _predictions(analysis: Analysis) -> tuple[MeasuredSeries, np.ndarray, np.ndarray]:
    """Series of the final model (a sensor delay re-measures) and the before/after
    predictions on it."""
    chosen = analysis.chosen
    series = chosen.series or analysis.base.series
    assert series is not None and chosen.fit is not None
    return series, analysis.base_prediction(series), chosen.fit.prediction


def write_report(
    analysis: Analysis, out_dir: Path, *, params: dict[str, Any], truth: Truth | None = None
) -> None:
    """Write report.json, residuals.csv, model.yaml and report.md (the plots:
    :func:`draw_plots`)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    series, before, after = _predictions(analysis)
    chosen = analysis.chosen
    effect_parameters = all_parameters(analysis, series)
    report: dict[str, Any] = {
        "effect": analysis.effect,
        "effects": [
            {
                "name": step.effect,
                "parameters": step.parameters,
                "cv_rmse": step.cv_rmse,
                "bic": step.bic,
            }
            for step in analysis.steps
        ],
        "effect_parameters": effect_parameters,
        "delays": dict(chosen.delays) or dict.fromkeys(CHANNEL_DELAY_KEYS.values(), 0.0),
        "delays_note": "relative: only the lags between channels are identifiable; "
        "vehicle_speed_delay is pinned at 0",
        "surface_changes": list(analysis.surface_changes),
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
        "rounds": [
            {name: _score_dict(s) for name, s in scores.items()} for scores in analysis.rounds
        ],
    }
    if truth is not None:
        true_mu = truth.at(series.t, "mu")
        report["truth_rmse_before"] = float(np.sqrt(np.mean((before - true_mu) ** 2)))
        report["truth_rmse_after"] = float(np.sqrt(np.mean((after - true_mu) ** 2)))
    (out_dir / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    _write_residuals(out_dir / "residuals.csv", series, before, after)
    _write_model(out_dir / "model.yaml", params, analysis, effect_parameters)
    _write_markdown(out_dir / "report.md", report)


def draw_plots(
    analysis: Analysis, out_dir: Path, executor: Executor | None = None
) -> list[Future[None]]:
    """residuals.png (residuals against each candidate's driver, before and after) and
    curves.png (the adhesion-creepage curves), drawn side by side on ``executor`` (None:
    here, one after the other): their futures, done once written."""
    series, before, after = _predictions(analysis)
    out_dir = Path(out_dir)
    return [
        submit(executor, _plot_residuals, out_dir / "residuals.png", analysis, series),
        submit(
            executor, _plot_curves, out_dir / "curves.png", analysis.effects, series, before, after
        ),
    ]


def all_parameters(analysis: Analysis, series: MeasuredSeries) -> dict[str, float]:
    """Every parameter of the final model: the effects' fitted ones, the values they took
    from the recording (speed_dependence's V_ref), the delays."""
    chosen = analysis.chosen
    assert chosen.fit is not None
    values = dict(chosen.fit.effect_parameters)
    for name in analysis.effects:
        values |= EFFECTS[name].fixed_values(series.drivers())
    return values | dict(chosen.delays)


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


def model_params(
    analysis: Analysis, effect_parameters: dict[str, float], *, segment: int = 0
) -> dict[str, Any]:
    """The estimator keys of the analysed model: law, effects, their parameters, delays,
    and the fitted curve of surface ``segment`` as the online filter's prior (k_S/k_A as
    the fixed ratio, since the online filter ties them; the law parameters and k_A as
    prior centres; a prior spread of MODEL_PRIOR_SPREAD)."""
    values: dict[str, Any] = {
        "friction_law": analysis.law,
        "effect": analysis.effect,
        "effects": list(analysis.effects) or ["none"],
    }
    values |= dict.fromkeys(CHANNEL_DELAY_KEYS.values(), 0.0)
    values |= {k: float(v) for k, v in effect_parameters.items()}
    fit = _fit(analysis.chosen)
    law = analysis.curve.as_dict((fit.segment_law_u or (fit.law_u,))[segment])
    values["slip_area_ratio"] = min(max(law["k_S"] / law["k_A"], 0.02), 1.0)
    values |= {f"{PRIOR_PREFIX}{k}": v for k, v in law.items() if k != "k_S"}
    values["prior_spread"] = MODEL_PRIOR_SPREAD
    return values


def _write_model(
    path: Path, params: dict[str, Any], analysis: Analysis, effect_parameters: dict[str, float]
) -> None:
    values = dict(params) | model_params(analysis, effect_parameters)
    effects = ", ".join(analysis.effects) or "none"
    comment = f"written by wheel-rail-adhesion analyze: {analysis.law} with effects {effects}"
    path.write_text(params_file_text(values, comments=[comment]), encoding="utf-8")


def _write_markdown(path: Path, report: dict[str, Any]) -> None:
    lines = [
        "# Model analysis",
        "",
        f"Friction law: `{report['friction_law']}`. Effects added, in order: "
        f"**{', '.join(e['name'] for e in report['effects']) or 'none'}**.",
        "",
        f"Changes of surface at: {', '.join(f'{t:.3f}' for t in report['surface_changes'])}"
        if report["surface_changes"]
        else "No change of surface.",
        "",
        "Stamping delays (relative; vehicle speed pinned at 0): "
        + ", ".join(f"{k} {v * 1e3:.1f} ms" for k, v in report["delays"].items()),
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


def _plot_residuals(path: Path, analysis: Analysis, series: MeasuredSeries) -> None:
    """The residuals against each candidate's driver, before and after it, into ``path``."""
    from matplotlib.figure import Figure

    names = [n for n in analysis.candidates if n in EFFECTS]
    height = 2.4 * len(names)  # [in]
    fig = Figure(figsize=(8, height))
    axes = fig.subplots(len(names), 1, squeeze=False)
    # margins of 0.15 in above and 0.55 in below for the tick and axis labels, fixed:
    # tight_layout would measure every text first, which costs more than the panels
    fig.subplots_adjust(
        left=0.1, right=0.98, top=1.0 - 0.15 / height, bottom=0.55 / height, hspace=0.42
    )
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
    fig.savefig(path, dpi=110)


def _plot_curves(
    path: Path,
    effects: Sequence[str],
    series: MeasuredSeries,
    before: np.ndarray,
    after: np.ndarray,
) -> None:
    """The measured pairs and the curves of the base and the final model into ``path``."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 4.5), layout="tight")
    ax = fig.subplots()
    ax.plot(series.creepage, series.adhesion, ".", ms=2, color="0.6", label="measured")
    order = np.argsort(series.t)
    ax.plot(series.creepage[order], before[order], "-", lw=1, label="base model")
    label = "with " + (", ".join(effects) or "none")
    ax.plot(series.creepage[order], after[order], "-", lw=1, label=label)
    ax.set_xscale("symlog", linthresh=1e-3)
    ax.set_xlabel("creepage s [-]")
    ax.set_ylabel("adhesion coefficient mu [-]")
    ax.legend()
    fig.savefig(path, dpi=110)


def summary_line(analysis: Analysis, out_dir: Path) -> str:
    """One line for the terminal: the effects and the held-out error before and after."""
    return (
        f"effects: {', '.join(analysis.effects) or 'none'}  "
        f"held-out RMSE {analysis.base.cv_rmse:.5f} -> "
        f"{analysis.chosen.cv_rmse:.5f}  (report: {Path(out_dir) / 'report.md'})"
    )
