"""Acceptance of the online estimator on the bundled roller-rig recordings (issue 3)."""

from __future__ import annotations

from dataclasses import replace

import claims
import numpy as np
import pytest
from conftest import BAGS, RECORDINGS, clean_run, recording_samples, rig_of, run_estimator

from wheel_rail_adhesion.bag.truth import limit_errors, load_truth, score_limits
from wheel_rail_adhesion.errors import ConfigurationError
from wheel_rail_adhesion.estimation.estimator import (
    AdhesionEstimate,
    AdhesionEstimator,
    AxleStatus,
    EstimatorConfig,
)
from wheel_rail_adhesion.estimation.samples import BRAKE_TORQUE, WHEEL_SPEED

LAWS = ("polach_exponential", "auto")


def estimates(outputs) -> list[AdhesionEstimate]:
    return [o for o in outputs if isinstance(o, AdhesionEstimate)]


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("name", RECORDINGS)
def test_limit_accuracy_and_honest_sigma(name: str, law: str) -> None:
    scores = score_limits(estimates(clean_run(name, law)), load_truth(BAGS / name / "truth.csv"))
    claim = claims.accuracy(name, law)  # the README's row
    assert scores.samples_excited > 100 and scores.samples_unexcited > 50
    assert scores.median_error_excited <= claims.error_bound(claim.median_error_excited)
    assert scores.coverage_excited >= claims.coverage_bound(claim.coverage_excited)
    assert scores.coverage_unexcited >= claims.coverage_bound(claim.coverage_before)


@pytest.mark.parametrize("law", LAWS)
def test_follows_dry_to_wet_within_one_second(law: str) -> None:
    name = "rig_dry_to_wet_160kmh"
    truth = load_truth(BAGS / name / "truth.csv")
    water_on = truth.t[np.argmax(truth.columns["h"] > 0.5)]
    est = estimates(clean_run(name, law))
    error, _ = limit_errors(est, truth)
    stamps = np.array([e.stamp for e in est])
    after = stamps >= water_on + 1.0
    claim = claims.dry_to_wet(law)
    assert after.any()
    assert error[np.argmax(after)] <= claims.error_bound(claim.error_one_second_after)
    assert np.all(error[after] <= claims.error_bound(claim.error_max_after))  # and stays there


def test_sigma_large_before_excitation_small_after() -> None:
    est = estimates(clean_run("rig_dry_120kmh", "polach_exponential"))
    rel = np.array([e.adhesion_limit_std / e.adhesion_limit for e in est])
    status = [e.status for e in est]
    assert status[0] == "not_excited" and "ok" in status
    assert np.median(rel[:50]) > 0.3  # prior only: the rig has not braked yet
    assert np.median(rel[[s == "ok" for s in status]]) < 0.05


@pytest.mark.parametrize("name", ["rig_dry_120kmh", "rig_dry_to_wet_160kmh"])
def test_wheel_speed_spikes_move_the_limit_less_than_one_percent(name: str) -> None:
    samples = list(recording_samples(name))
    rng = np.random.default_rng(7)
    wheel = [i for i, s in enumerate(samples) if s.channel == WHEEL_SPEED]
    for i in rng.choice(wheel, size=claims.SPIKES, replace=False):
        kick = claims.SPIKE_SIZE * rng.choice([-1, 1])
        samples[i] = replace(samples[i], value=samples[i].value + kick)
    spiky, estimator = run_estimator(name, samples)
    assert estimator.counters["spike"] >= 55
    clean = [e for e in estimates(clean_run(name, "polach_exponential")) if e.status == "ok"]
    spiky_est = estimates(spiky)
    t_spiky = np.array([e.stamp for e in spiky_est])
    v_spiky = np.array([e.adhesion_limit for e in spiky_est])
    t_clean = np.array([e.stamp for e in clean])
    v_clean = np.array([e.adhesion_limit for e in clean])
    deviation = np.abs(np.interp(t_clean, t_spiky, v_spiky) - v_clean) / v_clean
    assert len(clean) > 300
    assert deviation.max() < claims.SPIKE_DEVIATION


def test_stale_brake_torque_publishes_no_limit_and_recovers() -> None:
    name = "rig_dry_120kmh"
    samples = recording_samples(name)
    t0 = samples[0].stamp
    cut = (t0 + 10.0, t0 + 10.6)  # 0.6 s without brake torque, timeout 0.2 s
    kept = [s for s in samples if not (s.channel == BRAKE_TORQUE and cut[0] <= s.stamp < cut[1])]
    out, _ = run_estimator(name, kept)
    timeout = EstimatorConfig().stale_timeout
    inside = [o for o in out if cut[0] + timeout + 0.05 < o.stamp < cut[1] - 0.05]
    assert inside and all(isinstance(o, AxleStatus) and o.reason == "stale" for o in inside)
    assert all(BRAKE_TORQUE in o.channels for o in inside)
    after = [o for o in out if o.stamp > cut[1] + 0.1]
    assert isinstance(after[0], AdhesionEstimate) or isinstance(after[1], AdhesionEstimate)
    assert sum(isinstance(o, AdhesionEstimate) for o in after) > 0.95 * len(after)


def test_stale_wheel_speed_is_reported_from_the_data_clock() -> None:
    name = "rig_dry_120kmh"
    samples = recording_samples(name)
    t0 = samples[0].stamp
    cut = (t0 + 10.0, t0 + 10.6)
    kept = [s for s in samples if not (s.channel == WHEEL_SPEED and cut[0] <= s.stamp < cut[1])]
    _, estimator = run_estimator(name, [s for s in kept if s.stamp < t0 + 10.5])
    stale = estimator.stale_axles()
    assert [s.axle for s in stale] == ["wheelset_1"] and stale[0].channels == (WHEEL_SPEED,)
    out, estimator = run_estimator(name, kept)
    in_cut = [o for o in estimates(out) if cut[0] + 0.05 < o.stamp < cut[1] - 0.05]
    assert not in_cut
    assert not estimator.stale_axles()  # data came back


def test_unknown_axle_and_nan_are_counted_not_fatal() -> None:
    name = "rig_wet_200kmh"
    samples = list(recording_samples(name))
    i = next(i for i in range(500, len(samples)) if samples[i].channel == WHEEL_SPEED)
    j = next(j for j in range(i + 1, len(samples)) if samples[j].channel == BRAKE_TORQUE)
    samples[i] = replace(samples[i], axle="wheelset_9")
    samples[j] = replace(samples[j], value=float("nan"))
    out, estimator = run_estimator(name, samples)
    assert estimator.counters["unknown_axle"] == 1  # each refused for its own reason
    assert estimator.counters["non_finite"] == 1
    clean = estimates(clean_run(name, "polach_exponential"))
    assert len(estimates(out)) == len(clean) > 1400  # the two refusals cost no estimate


def test_another_estimators_axles_are_skipped_not_refused_and_change_nothing() -> None:
    """One estimator per group of axles (``other_axles``): the readings of the other
    group's wheelset on the same topics are counted as skipped, never refused, and the
    own axle's estimates are exactly those of an estimator that never saw them."""
    name = "rig_wet_200kmh"
    rig = rig_of(name)
    own = rig.axles[0]
    samples = recording_samples(name)
    theirs = [replace(s, axle="bogie_2_axle_1") for s in samples if s.axle == own]
    mixed = sorted([*samples, *theirs], key=lambda s: s.stamp)  # stable: ours first
    estimator = AdhesionEstimator(rig, EstimatorConfig(other_axles=("bogie_2_axle_1",)))
    out = [o for s in mixed for o in estimator.add(s)] + estimator.flush()
    assert estimator.counters["other_axle_samples"] == len(theirs) > 10_000
    assert estimator.counters["unknown_axle"] == 0
    clean = estimates(clean_run(name, "polach_exponential"))
    assert [(e.stamp, e.adhesion_limit) for e in estimates(out)] == [
        (e.stamp, e.adhesion_limit) for e in clean
    ]
    with pytest.raises(ConfigurationError, match=f"owns.*{own}"):
        AdhesionEstimator(rig, EstimatorConfig(other_axles=(own,)))


def test_the_key_table_defaults_are_the_configuration_defaults() -> None:
    from wheel_rail_adhesion.config.keys import ESTIMATOR_KEYS

    table = {key.name: key.default for key in ESTIMATOR_KEYS}
    assert EstimatorConfig.from_params(table) == EstimatorConfig()
    assert EstimatorConfig.from_params(EstimatorConfig().to_params()) == EstimatorConfig()


def test_measurements_are_what_the_filters_get_also_across_a_restarted_clock() -> None:
    from conftest import rig_of

    from wheel_rail_adhesion.estimation.estimator import AdhesionEstimator

    name = "rig_dry_to_wet_160kmh"
    samples = recording_samples(name)[:3000]  # ~5 s
    looped = samples + samples  # a looping bag: the stamps jump back and repeat
    outputs, estimator = run_estimator(name, looped)
    assert estimator.counters["time_jumps"] == 1
    fed = [(e.stamp, e.creepage, e.adhesion) for e in estimates(outputs)]
    measured = AdhesionEstimator(rig_of(name)).measurements(looped, "wheelset_1")
    assert [(m.stamp, m.creepage, m.adhesion) for m in measured] == fed
    half = len(fed) // 2
    assert [s for s, *_ in fed[half:]] == [s for s, *_ in fed[:half]]
    # the restart forgot everything: the same again once the wheel-acceleration window
    # holds no sample refused while the restart was being confirmed
    window = 2
    assert estimator.counters["stale_stamp"] == 2
    assert fed[half + window :] == fed[window:half] and fed[half] != fed[0]
    with pytest.raises(ValueError, match="unknown axle 'wheelset_9'"):
        next(AdhesionEstimator(rig_of(name)).measurements(samples, "wheelset_9"))


def test_the_water_is_reported_as_a_change_of_surface() -> None:
    name = "rig_dry_to_wet_160kmh"
    truth = load_truth(BAGS / name / "truth.csv")
    water_on = truth.t[np.argmax(truth.columns["h"] > 0.5)]
    outputs, estimator = run_estimator(name, recording_samples(name))
    flagged = np.array([e.stamp for e in estimates(outputs) if e.surface_change]) - water_on
    assert estimator.counters["surface_changes"] == len(flagged) >= 1
    after = flagged[flagged >= 0.0]
    assert after.size and after[0] <= claims.error_bound(claims.SURFACE_FLAG_DELAY)
    in_window = flagged[(flagged >= 0.0) & (flagged <= claims.SURFACE_FLAG_WINDOW)]
    assert in_window.size <= claims.SURFACE_FLAGS_IN_WINDOW_MAX
    false = flagged.size - in_window.size  # before the water, or long after it
    assert false <= claims.FALSE_SURFACE_FLAGS_MAX, flagged


def test_every_estimate_names_the_effects_and_calibrations_in_use() -> None:
    """What a controller reads in the typed message's effects / calibration_* fields: the
    model the estimate was made with (the plain model's estimates carry none)."""
    name = "rig_dry_120kmh"
    samples = recording_samples(name)[:2000]
    thermal = {"thermal_sensitivity": 2e-6, "thermal_time_constant": 2.0}
    config = EstimatorConfig(
        effects=("thermal",),
        effect_parameters=thermal | {"thermal_onset_power": 1.5e4},
        brake_torque_delay=0.04,
    )
    estimator = AdhesionEstimator(rig_of(name), config)
    modelled = estimates(out for s in samples for out in estimator.add(s))
    assert modelled and {
        (e.effects, e.calibration_names, e.calibration_values) for e in modelled
    } == {
        (
            ("thermal",),
            (
                "thermal_sensitivity",
                "thermal_time_constant",
                "thermal_onset_power",
                "brake_torque_delay",
            ),
            (2e-6, 2.0, 1.5e4, 0.04),
        )
    }
    plain = estimates(run_estimator(name, samples)[0])
    assert plain and all(
        e.effects == e.calibration_names == e.calibration_values == () for e in plain
    )
