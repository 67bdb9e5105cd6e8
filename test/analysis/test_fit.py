"""The analyser: 'none' on a clean recording, the right effect on data that has one."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from conftest import BAGS, recording_samples, rig_of

from wheel_rail_adhesion.analysis.fit import (
    TRANSITION,
    CreepModel,
    Fit,
    MeasuredSeries,
    finish_fit,
    measure,
)
from wheel_rail_adhesion.analysis.gates import choose_effect
from wheel_rail_adhesion.analysis.scoring import score_candidate
from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.physics.contact import ContactPatch
from wheel_rail_adhesion.physics.effects import EFFECTS

NAME = "rig_dry_120kmh"


@pytest.fixture(scope="module")
def series():
    return measure(recording_samples(NAME), rig_of(NAME))


@pytest.fixture(scope="module")
def curve():
    rig = rig_of(NAME)
    return CreepCurve(
        "polach_exponential",
        ContactPatch(rig.contact_semi_axis_a, rig.contact_semi_axis_b, rig.normal_load),
    )


def test_base_fit_recovers_the_recorded_curve(series, curve) -> None:
    fit = _base_fit(curve, series)
    assert fit.rmse < 0.004  # the noise level of the measured adhesion
    params = curve.as_dict(fit.law_u)
    assert 0.35 < params["mu0"] < 0.5


def test_no_effect_in_a_clean_recording(series, curve) -> None:
    base = score_candidate(curve, series, None, "none")
    scores = {
        name: score_candidate(curve, series, EFFECTS[name], name)
        for name in ("thermal", "cleaning", "creepage_offset", "speed_dependence")
    }
    assert choose_effect(base, scores) == "none"


@pytest.mark.parametrize(
    ("name", "true"),
    [
        ("cleaning", {"cleaning_gain": 0.5, "cleaning_energy": 3e5, "recontamination_time": 5.0}),
        (
            "thermal",
            {"thermal_sensitivity": 2e-6, "thermal_time_constant": 2.0, "thermal_onset_power": 2e4},
        ),
    ],
)
def test_a_synthetic_effect_is_named_and_halves_the_held_out_error(
    series, curve, name, true
) -> None:
    base_fit = _base_fit(curve, series)
    model = CreepModel(curve, EFFECTS[name])
    z = np.concatenate(
        [base_fit.law_u, [p.to_unbounded(true[p.name]) for p in model.effect_parameters]]
    )
    rng = np.random.default_rng(0)
    synthetic = replace(
        series, adhesion=model.predict(z, series) + rng.normal(0, 0.002, len(series))
    )
    base = score_candidate(curve, synthetic, None, "none")
    scores = {
        n: score_candidate(curve, synthetic, EFFECTS[n], n)
        for n in ("thermal", "cleaning", "creepage_offset", "speed_dependence")
    }
    assert choose_effect(base, scores) == name
    assert scores[name].cv_rmse <= 0.5 * base.cv_rmse


def test_the_batched_jacobian_is_the_finite_difference_of_the_prediction(series, curve) -> None:
    """CreepModel.jacobian (the law columns of each segment in one batched evaluation)
    equals scipy's '2-point' differences of CreepModel.predict, column by column, with two
    segments and two effects (a creepage shift and a friction scale)."""
    from scipy.optimize._numdiff import approx_derivative

    split = replace(series, changes=(float(series.t[len(series) // 2]),))
    model = CreepModel(curve, [EFFECTS["creepage_offset"], EFFECTS["cleaning"]], n_segments=2)
    law = _base_fit(curve, series).law_u
    effects = {"creepage_offset": 1e-3, "cleaning_gain": 0.4, "cleaning_energy": 2e5}
    effects["recontamination_time"] = 3.0
    z = np.concatenate(
        [law, law + 0.1, [p.to_unbounded(effects[p.name]) for p in model.effect_parameters]]
    )
    ours = model.jacobian(z, split)
    theirs = approx_derivative(lambda x: model.predict(x, split), z, method="2-point")
    assert ours.shape == theirs.shape == (len(split), len(z))
    scale = np.max(np.abs(theirs), axis=0)
    assert np.all(scale > 0)  # every parameter moves the prediction
    assert np.max(np.abs(ours - theirs) / scale) < 1e-6
    second = split.segment == 1
    assert np.all(ours[second, : curve.dim] == 0.0)  # the first law leaves segment 1 alone


def test_the_transition_around_a_change_of_surface_is_fitted_by_neither_law(series, curve) -> None:
    """Measurements within TRANSITION of a change are left out of the fit and the scores:
    garbage there (a slip controller overshooting as the water arrives) moves neither the
    fitted law nor the held-out error."""
    change = float(series.t[len(series) // 2])
    split = replace(series, changes=(change,))
    near = np.abs(split.t - change) <= TRANSITION
    assert near.any() and np.array_equal(split.settled, ~near)
    garbage = replace(split, adhesion=np.where(near, 0.0, split.adhesion))
    clean_score = score_candidate(curve, split, None, "none")
    garbage_score = score_candidate(curve, garbage, None, "none")
    assert garbage_score.cv_rmse == pytest.approx(clean_score.cv_rmse, rel=1e-6)
    assert garbage_score.rmse == pytest.approx(clean_score.rmse, rel=1e-6)
    assert series.settled.all()  # no change, nothing left out


def test_measure_refuses_a_recording_without_braking() -> None:
    samples = [s for s in recording_samples(NAME) if s.stamp < recording_samples(NAME)[0].stamp + 2]
    with pytest.raises(ValueError, match="no braking"):
        measure(samples, rig_of(NAME))


def test_analyze_writes_its_report(tmp_path) -> None:
    import json

    import yaml

    from wheel_rail_adhesion.analysis.report import run_analysis
    from wheel_rail_adhesion.config.rig_sheet import load_params_file
    from wheel_rail_adhesion.estimation.estimator import EstimatorConfig

    analysis = run_analysis(BAGS / NAME, out_dir=tmp_path)
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["effect"] == analysis.effect == "none"
    for key in (
        "effect_parameters",
        "rmse_before",
        "rmse_after",
        "cv_rmse_before",
        "cv_rmse_after",
        "candidates",
    ):
        assert key in report
    assert set(report["candidates"]) == {
        "none",
        "thermal",
        "cleaning",
        "creepage_offset",
        "sensor_delay",
        "speed_dependence",
    }
    header = (tmp_path / "residuals.csv").read_text().splitlines()[0]
    assert header == "t,creepage,adhesion_measured,adhesion_before,adhesion_after"
    params = load_params_file(tmp_path / "model.yaml")
    assert EstimatorConfig.from_params(params).effect == "none"
    assert yaml.safe_load((tmp_path / "model.yaml").read_text())
    for f in ("report.md", "residuals.png", "curves.png"):
        assert (tmp_path / f).stat().st_size > 0


def test_analyze_reads_its_params_as_the_replay_does(tmp_path) -> None:
    from wheel_rail_adhesion.analysis.report import run_analysis
    from wheel_rail_adhesion.config.rig_sheet import RIG_KEYS, load_params_file

    estimator_only = tmp_path / "tuned.yaml"  # no rig keys: those come from BAG/rig.yaml
    estimator_only.write_text("adhesion_estimator:\n  ros__parameters:\n    model_noise: 0.005\n")
    run_analysis(BAGS / NAME, params=estimator_only, out_dir=tmp_path / "an")
    model = load_params_file(tmp_path / "an" / "model.yaml")
    assert model["model_noise"] == 0.005
    rig = load_params_file(BAGS / NAME / "rig.yaml")
    assert {k: model[k] for k in RIG_KEYS} == rig

    estimator_only.write_text("adhesion_estimator:\n  ros__parameters:\n    model_noise: -1.0\n")
    with pytest.raises(ValueError, match=r"model_noise = -1\.0 below its minimum"):
        run_analysis(BAGS / NAME, params=estimator_only, out_dir=tmp_path / "bad")
    assert not (tmp_path / "bad").exists()


def _base_fit(curve: CreepCurve, series: MeasuredSeries) -> Fit:
    """The base model (the law alone) fitted on all of ``series``."""
    model = CreepModel(curve)
    return finish_fit(model, series, "none", model.fit(series))
