"""Forward selection: a round scored on worker processes is the serial round; and the
acceptance of issue 13 (``loop_acceptance``, minutes) on simulated recordings whose rig.yaml
declares nothing: two effects at once, a late torque channel, a change of surface under slip
control; and with analyze's model.yaml the online limit within 2 % (median) and its +-2
sigma band holding the truth at least 90 % of the time on every case."""

from __future__ import annotations

import json
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import pytest
from conftest import recording_samples, rig_of

from wheel_rail_adhesion.analysis.report import run_analysis
from wheel_rail_adhesion.analysis.selection import analyze_samples
from wheel_rail_adhesion.sim.scenarios import get_scenario
from wheel_rail_adhesion.sim.simulate import simulate_to_bag

acceptance = pytest.mark.loop_acceptance

CASES: dict[str, tuple[str, dict[str, Any]]] = {
    # cleaning and a worn wheel (1.2 mm on R = 0.46 m) together
    "two_effects": (
        "sweep_with_cleaning",
        {
            "duration": 20.0,
            "effects.creepage_offset.enabled": True,
            "effects.creepage_offset.radius_error": 0.0026,
        },
    ),
    # the brake-torque channel stamped 40 ms late
    "torque_lag": (
        "sweep_dry_120",
        {
            "duration": 20.0,
            "effects.sensor_delay.enabled": True,
            "effects.sensor_delay.channel": "brake_torque",
            "effects.sensor_delay.delay": 0.04,
        },
    ),
    # slip-controlled braking at s = 0.003 through a dry-to-wet change at 9 s
    "dry_to_wet": ("slip_control_dry_to_wet_160", {"creepage.knots": [[1.5, 0.0], [3.0, 0.003]]}),
}


def test_candidates_scored_on_worker_processes_are_scored_as_in_series() -> None:
    """The executor changes where a round's candidates are fitted, not the outcome: every
    round's scores equal, number for number and in order, those of the serial selection."""
    name = "rig_dry_to_wet_160kmh"
    samples, rig = recording_samples(name), rig_of(name)
    candidates = ["cleaning", "creepage_offset", "speed_dependence"]
    serial = analyze_samples(samples, rig, candidates=candidates)
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(2, mp_context=context) as pool:
        parallel = analyze_samples(samples, rig, candidates=candidates, executor=pool)
    assert parallel.effects == serial.effects
    assert parallel.surface_changes == serial.surface_changes
    assert len(parallel.rounds) == len(serial.rounds) >= 1
    for ours, theirs in zip(parallel.rounds, serial.rounds, strict=True):
        assert list(ours) == list(theirs)
        for key in theirs:
            assert (ours[key].cv_rmse, ours[key].bic) == (theirs[key].cv_rmse, theirs[key].bic)
            assert ours[key].parameters == theirs[key].parameters


@pytest.fixture(scope="module")
def reports(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, Any]]:
    root = tmp_path_factory.mktemp("issue13")
    out = {}
    for i, (case, (scenario, overrides)) in enumerate(CASES.items()):
        bag = simulate_to_bag(scenario, root / f"rec_{i}", overrides=overrides)
        assert "effect" not in (bag / "rig.yaml").read_text()  # nothing declared
        run_analysis(bag, out_dir=root / f"an_{i}")
        out[case] = json.loads((root / f"an_{i}" / "report.json").read_text())
    return out


@acceptance
def test_two_effects_at_once_are_both_named(reports: dict[str, dict[str, Any]]) -> None:
    report = reports["two_effects"]
    names = [e["name"] for e in report["effects"]]
    assert sorted(names) == ["cleaning", "creepage_offset"]
    assert report["effect"] == names[0]
    for e in report["effects"]:
        assert set(e) == {"name", "parameters", "cv_rmse", "bic"}
        assert set(e["parameters"]) <= set(report["effect_parameters"])
    assert report["surface_changes"] == []


@acceptance
def test_a_torque_lag_is_found_relative_to_the_speed_channels(
    reports: dict[str, dict[str, Any]],
) -> None:
    report = reports["torque_lag"]
    assert [e["name"] for e in report["effects"]] == ["sensor_delay"]
    delays = report["delays"]
    assert delays["vehicle_speed_delay"] == 0.0  # pinned: only relative lags
    lag = delays["brake_torque_delay"] - 0.5 * (
        delays["wheel_speed_delay"] + delays["vehicle_speed_delay"]
    )
    assert abs(lag - 0.04) <= 0.005


@acceptance
def test_a_change_of_surface_is_a_segment_not_an_effect(
    reports: dict[str, dict[str, Any]],
) -> None:
    report = reports["dry_to_wet"]
    config = get_scenario("slip_control_dry_to_wet_160").config
    change = config.clock_start + config.supply.changes[0][0]
    assert report["effects"] == [] and report["effect"] == "none"
    assert len(report["surface_changes"]) == 1
    assert abs(report["surface_changes"][0] - change) <= 1.0


@acceptance
@pytest.mark.parametrize("case", list(CASES))
def test_model_yaml_brings_the_limit_within_2_percent(
    reports: dict[str, dict[str, Any]], case: str
) -> None:
    after = reports[case]["limit_after"]
    assert after["median_error"] <= 0.02
    assert after["coverage"] >= 0.90
