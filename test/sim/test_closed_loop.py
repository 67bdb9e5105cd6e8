"""The closed-loop rig: the plant's physics, the metrics, and short closed-loop runs with
each controller (the full demo is ``make wsp-demo``)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheel_rail_adhesion.control.creepage_loop import BRAKING, MOTORING
from wheel_rail_adhesion.sim.closed_loop import (
    CONTROLLERS,
    DEMO_SCENARIOS,
    ESTIMATOR_GUIDED,
    FIXED_CREEPAGE,
    ORACLE,
    LoopPlant,
    LoopRun,
    LoopScenario,
    WetPatches,
    build_contact,
    dry_tuned_creepage,
    loop_metrics,
    run_loop,
)
from wheel_rail_adhesion.sim.scenarios import BUNDLED_RIG, KMH
from wheel_rail_adhesion.sim.true_effects import RigEffects

DRY_200 = LoopScenario("dry_200", BRAKING, 200.0 * KMH, 5.0 * KMH, WetPatches(), RigEffects())


def test_wet_patches_by_distance() -> None:
    patches = WetPatches(((10.0, 20.0), (30.0, 35.0)))
    assert [patches.supply(x) for x in (0.0, 10.0, 19.9, 20.0, 32.0, 40.0)] == [
        0.0,
        1.0,
        1.0,
        0.0,
        1.0,
        0.0,
    ]


def test_free_rolling_plant_keeps_its_speed() -> None:
    plant = LoopPlant(DRY_200)
    for _ in range(500):
        plant.step(0.0, 0.002)
    assert plant.speed == pytest.approx(200.0 * KMH, rel=1e-9)
    assert abs(plant.creepage) < 1e-9
    assert plant.distance == pytest.approx(200.0 * KMH * 1.0, rel=1e-6)


def test_braked_plant_decelerates_by_the_transmitted_adhesion() -> None:
    """Held torque T_b: wheel and vehicle decelerate together, a = T_b R / (m_e R^2 + J)
    (the two equations of motion with domega/dt = a/R), and the rails transmit
    mu = m_e a / (n Q)."""
    rig = BUNDLED_RIG
    plant = LoopPlant(DRY_200)
    torque = 0.2 * rig.contacts_per_axle * rig.normal_load * rig.wheel_radius  # mu = 0.2
    for _ in range(1000):  # 2 s: the actuator and the wheel have settled
        plant.step(torque, 0.002)
    v0 = plant.speed
    for _ in range(500):
        plant.step(torque, 0.002)
    deceleration = (v0 - plant.speed) / 1.0
    m_e, R = DRY_200.equivalent_mass, rig.wheel_radius
    expected = torque * R / (m_e * R**2 + rig.wheel_inertia)
    assert deceleration == pytest.approx(expected, rel=1e-3)
    mu = build_contact(DRY_200).adhesion(plant.creepage, plant.speed, 0.0)
    n_q = rig.contacts_per_axle * rig.normal_load
    assert float(mu) == pytest.approx(m_e * expected / n_q, rel=1e-3)


def test_worn_wheel_shifts_the_oracles_measured_optimum() -> None:
    worn = dataclasses.replace(DEMO_SCENARIOS[0], patches=WetPatches())
    plant = LoopPlant(worn)
    s_opt = float(build_contact(worn).limit(plant.speed, 0.0, 0.0)[1])
    e = plant.radius_error
    assert e == pytest.approx(-0.003)
    assert plant.optimal_measured_creepage() == pytest.approx((s_opt + e) / (1.0 + e))


def test_dry_tuned_creepage_lies_between_the_dry_optima_of_the_speed_range() -> None:
    contact = build_contact(DRY_200)
    _, s_fast = contact.limit(200.0 * KMH, 0.0, 0.0)
    _, s_slow = contact.limit(5.0 * KMH, 0.0, 0.0)
    assert float(s_fast) < dry_tuned_creepage(DRY_200) < float(s_slow)


def test_metrics_utilisation_and_wheel_lock() -> None:
    t = np.arange(0.0, 2.0, 0.004)
    trace = {
        "t": t,
        "V": np.linspace(50.0, 1.0, t.size),
        "x": 50.0 * t,
        "s": np.where((t > 0.5) & (t < 1.1), 0.35, 0.01),
        "mu": np.full(t.size, 0.3),
        "mu_max": np.full(t.size, 0.4),
    }
    m = loop_metrics(trace, DRY_200)
    assert m.adhesion_utilisation == pytest.approx(0.75)
    assert m.max_creepage == pytest.approx(0.35)
    assert m.wheel_lock  # 0.6 s above 0.3
    trace["s"] = np.where((t > 0.5) & (t < 0.9), 0.35, 0.01)
    assert not loop_metrics(trace, DRY_200).wheel_lock  # 0.4 s only


def test_unknown_controller_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown controller"):
        run_loop(DRY_200, "bang_bang")


@pytest.fixture(scope="module")
def short_runs() -> dict[str, LoopRun]:
    """3 s of braking from 200 km/h on dry rail with each controller."""
    return {c: run_loop(DRY_200, c, max_duration=3.0) for c in CONTROLLERS}


def test_short_dry_braking_with_each_controller(short_runs: dict[str, LoopRun]) -> None:
    for controller, run in short_runs.items():
        m = run.metrics
        assert not m.wheel_lock, controller
        assert m.max_creepage < 0.05, controller
    oracle = short_runs[ORACLE].metrics.adhesion_utilisation
    fixed = short_runs[FIXED_CREEPAGE].metrics.adhesion_utilisation
    guided = short_runs[ESTIMATOR_GUIDED].metrics.adhesion_utilisation
    assert oracle > 0.9
    assert fixed > 0.85
    assert guided > 0.85
    assert short_runs[ESTIMATOR_GUIDED].counters["estimates"] > 100


def test_guided_controller_holds_creepage_near_the_estimated_optimum(
    short_runs: dict[str, LoopRun],
) -> None:
    trace = short_runs[ESTIMATOR_GUIDED].trace
    late = (trace["t"] > 1.5) & np.isfinite(trace["estimate_s_opt"])
    ratio = np.median(trace["s_measured"][late] / trace["estimate_s_opt"][late])
    assert 0.6 < ratio < 1.1


def test_short_motoring_run_accelerates() -> None:
    motoring = dataclasses.replace(DEMO_SCENARIOS[2], effects=RigEffects(), patches=WetPatches())
    assert motoring.mode == MOTORING
    run = run_loop(motoring, FIXED_CREEPAGE, max_duration=4.0)
    assert run.trace["V"][-1] > run.trace["V"][0] + 2.0
    assert np.all(run.trace["torque"] <= 1e-9)  # motoring: negative torque on the contract
