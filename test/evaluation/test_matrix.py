"""Tests of the matrix design: every axis covered, pairs of effects, two disjoint parts."""

from __future__ import annotations

from dataclasses import replace
from itertools import combinations

import numpy as np
import pytest

from wheel_rail_adhesion.evaluation.matrix import (
    ALL_TESTS,
    DIRECTIONS,
    LOW_SLIP_CONTROL,
    LOW_SLIP_SHARE,
    NOISE_FACTORS,
    PARTS,
    RIGS,
    SLIP_AREA_RATIOS,
    SURFACES,
    TESTS,
    MatrixScenario,
    build_matrix,
    select,
)
from wheel_rail_adhesion.sim.scenarios import KMH
from wheel_rail_adhesion.sim.simulator import build_contact

FAMILY = {
    "thermal": "thermal",
    "cleaning": "cleaning",
    "radius_p3mm": "radius",
    "radius_m3mm": "radius",
    "speed_dependence": "speed_dependence",
}


def family(effect: str) -> str:
    return FAMILY.get(effect, "delay")


@pytest.mark.parametrize("part", PARTS)
def test_every_axis_is_covered_in_each_part(part: str) -> None:
    runs = build_matrix(part)
    assert 50 <= len(runs) <= 150  # a designed matrix, not the factorial
    assert {r.surface for r in runs} == set(SURFACES)
    assert {r.test for r in runs} == set(ALL_TESTS)
    assert {r.direction for r in runs} == set(DIRECTIONS)
    assert {r.slip_area_ratio for r in runs} == set(SLIP_AREA_RATIOS)
    assert {r.noise for r in runs} == set(NOISE_FACTORS)
    speeds = {r.speed_kmh for r in runs}
    assert min(speeds) >= 80.0 and max(speeds) <= 300.0 and len(speeds) == 4
    # surface x test x direction is a full factorial among the runs without effects
    base = {(r.surface, r.test, r.direction) for r in runs if not r.effects and r.test in TESTS}
    assert len(base) == len(SURFACES) * len(TESTS) * len(DIRECTIONS)
    # and slip control well below the peak on every surface
    low = [r for r in runs if r.test == LOW_SLIP_CONTROL]
    assert {r.surface for r in low} == set(SURFACES) and not any(r.effects for r in low)
    # every effect alone, every pair of effect families
    singles = {r.effects[0] for r in runs if len(r.effects) == 1}
    assert {family(e) for e in singles} == {
        "thermal",
        "cleaning",
        "radius",
        "delay",
        "speed_dependence",
    }
    assert {"radius_p3mm", "radius_m3mm", "delay_torque_40ms", "delay_torque_100ms"} <= singles
    pairs = {frozenset(family(e) for e in r.effects) for r in runs if len(r.effects) == 2}
    assert pairs == {frozenset(p) for p in combinations(set(FAMILY.values()) | {"delay"}, 2)}
    assert len({r.name for r in runs}) == len(runs)


def test_the_parts_are_disjoint_in_seeds_speeds_and_rigs() -> None:
    tune, accept = build_matrix("tune"), build_matrix("accept")
    assert not {r.seed for r in tune} & {r.seed for r in accept}
    assert not {r.speed_kmh for r in tune} & {r.speed_kmh for r in accept}
    assert {r.rig for r in tune} == {"bundled"}
    assert {r.rig for r in accept} == set(RIGS) - {"bundled"}
    assert 300.0 in {r.speed_kmh for r in accept} and 80.0 in {r.speed_kmh for r in tune}


def test_selection_by_part_subset_and_name() -> None:
    assert len(select("all", "full")) == len(build_matrix("tune")) + len(build_matrix("accept"))
    small = select("tune", "small")
    assert 5 <= len(small) <= 12 and all(r.part == "tune" for r in small)
    assert {r.test for r in small} == set(TESTS)
    assert {r.direction for r in small} == set(DIRECTIONS)
    traction = select("all", "full", "traction")
    assert traction and all(r.direction == "traction" for r in traction)
    with pytest.raises(ValueError, match="unknown subset"):
        select("tune", "medium")
    with pytest.raises(ValueError, match="unknown part"):
        build_matrix("train")


def test_configurations_carry_the_settings() -> None:
    runs = {r.name: r for r in build_matrix("accept")}
    for run in runs.values():
        config = run.config()
        assert config.seed == run.seed and config.duration == run.duration
        assert config.rig == RIGS[run.rig]
        assert config.clean.k_S == pytest.approx(run.slip_area_ratio * config.clean.k_A)
        assert set(config.effects.enabled) == {
            {"radius": "creepage_offset", "delay": "sensor_delay"}.get(family(e), family(e))
            for e in run.effects
        }
        targets = np.array([k[1] for k in config.creepage.knots])
        sign = -1.0 if run.direction == "traction" else 1.0
        assert np.all(sign * targets >= 0.0) and np.any(targets != 0.0)
        supply = config.supply.supply(np.array([0.0, run.duration]))
        assert (
            supply.tolist()
            == {
                "dry": [0.0, 0.0],
                "wet": [1.0, 1.0],
                "dry_to_wet": [0.0, 1.0],
                "wet_to_dry": [1.0, 0.0],
            }[run.surface]
        )


def test_radius_error_is_three_millimetres_on_every_sheet() -> None:
    for run in select("all", "full", "radius"):
        config = run.config()
        true = config.effects.creepage_offset.true_radius(config.rig.wheel_radius)
        assert abs(true - config.rig.wheel_radius) == pytest.approx(0.003)


def test_slip_control_stays_below_and_wsp_goes_past_the_peak() -> None:
    for run in select("tune", "full"):
        if run.test == "sweep":
            continue
        config = run.config()
        contact = build_contact(config)
        layers = sorted({0.0 if s == "dry" else 1.0 for s in run.surface.split("_to_")})
        s_opt = [float(contact.limit(run.speed_kmh * KMH, h, 0.0)[1]) for h in layers]
        peak = max(abs(k[1]) for k in config.creepage.knots)
        if run.test == "slip_control":
            assert peak == pytest.approx(0.7 * min(s_opt))
        elif run.test == LOW_SLIP_CONTROL:
            assert peak == pytest.approx(LOW_SLIP_SHARE * min(s_opt))
            assert run.excitation_fraction == pytest.approx(0.5 * LOW_SLIP_SHARE)
        else:
            assert peak == pytest.approx(2.5 * max(s_opt))


def test_clean_means_no_effect_and_plain_noise() -> None:
    run = build_matrix("tune")[0]
    assert run.clean and not run.effects and run.noise == 1.0
    assert not replace(run, noise=3.0).clean
    assert not replace(run, effects=("thermal",)).clean
    with pytest.raises(ValueError, match="unknown effect"):
        MatrixScenario(**{**run.__dict__, "effects": ("rain",)})
