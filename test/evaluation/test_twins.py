"""Twin surfaces: a curve shown past its peak has none with another peak; readings held
well below the peak leave twins the simulator itself cannot tell apart there, whose peaks
differ by more than the error target, and the estimator publishes the same limit on both."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate
from wheel_rail_adhesion.evaluation.execute import default_estimator
from wheel_rail_adhesion.evaluation.matrix import LOW_SLIP_CONTROL, build_matrix
from wheel_rail_adhesion.evaluation.twins import (
    INDISTINGUISHABLE_CHI2,
    information_floor,
    run_floor,
    twin_range,
)
from wheel_rail_adhesion.physics.contact import ContactPatch
from wheel_rail_adhesion.sim.scenarios import BUNDLED_RIG
from wheel_rail_adhesion.sim.simulate import recording_samples
from wheel_rail_adhesion.sim.simulator import build_contact, simulate
from wheel_rail_adhesion.sim.true_contact import POLACH_WET, RigContact, SurfaceCondition

SPEED = 200.0 / 3.6  # [m/s]
NOISE = 0.0013  # std of a reading's adhesion [-] (the matrix's sensors x1)
WET = 1.0  # the layer of a fully wet band [-]


def _rig_contact(surface: SurfaceCondition) -> RigContact:
    """The simulator's own contact on the bundled rig, wet band of ``surface``."""
    rig = BUNDLED_RIG
    patch = ContactPatch(rig.contact_semi_axis_a, rig.contact_semi_axis_b, rig.normal_load)
    return RigContact(patch, surface, surface)


def _patch() -> ContactPatch:
    """The bundled rig's contact patch."""
    return _rig_contact(POLACH_WET).patch


def _optimal_creepage(surface: SurfaceCondition) -> float:
    return float(_rig_contact(surface).limit(SPEED, WET, 0.0)[1])


def test_a_curve_shown_past_its_peak_has_no_twin_with_another_peak() -> None:
    s_opt = _optimal_creepage(POLACH_WET)
    sweep = np.linspace(1e-4, 3.0 * s_opt, 600)  # a sweep through the peak and beyond
    twins = twin_range(POLACH_WET, _patch(), SPEED, sweep, np.full(sweep.size, NOISE**2))
    assert -2e-3 < twins.low <= 0.0 <= twins.high < 2e-3


def test_readings_held_well_below_the_peak_leave_twins_with_another_peak() -> None:
    """Held at a quarter of s_opt (a slip controller well below the peak, 18 s at 50 Hz),
    the readings leave a twin more than 10 % higher; checked on the simulator's own
    contact: its curve within chi^2 1 of the wet set's there, its peak (the simulator's
    truth) as found."""
    s_opt = _optimal_creepage(POLACH_WET)
    held = np.r_[np.linspace(1e-4, 0.25 * s_opt, 100), np.full(900, 0.25 * s_opt)]
    variance = np.full(held.size, NOISE**2)
    twins = twin_range(POLACH_WET, _patch(), SPEED, held, variance)
    assert twins.high > 0.10
    law = {k: twins.highest[k] for k in ("mu0", "A", "B")}
    twin = SurfaceCondition("polach_exponential", law, twins.highest["k_A"], twins.highest["k_S"])
    wet, other = _rig_contact(POLACH_WET), _rig_contact(twin)
    apart = other.adhesion(held, SPEED, WET) - wet.adhesion(held, SPEED, WET)
    assert float(np.sum(apart**2 / variance)) <= 1.01 * INDISTINGUISHABLE_CHI2
    peaks = [float(c.limit(SPEED, WET, 0.0)[0]) for c in (wet, other)]
    assert peaks[1] / peaks[0] - 1.0 == pytest.approx(twins.high, rel=1e-3)


def test_the_floor_is_the_equal_share_miss_of_a_surface_and_its_twin() -> None:
    for low, high in ((0.0, 0.2), (-0.2, 0.0), (-0.05, 0.3)):
        floor = information_floor(low, high)
        gap = high if high / (2 + high) >= -low / (2 + low) else low
        peak, twin = 1.0, 1.0 + gap
        estimate = 2.0 * peak * twin / (peak + twin)  # the same estimate on both
        assert abs(estimate - peak) / peak == pytest.approx(floor)
        assert abs(estimate - twin) / twin == pytest.approx(floor)
    assert information_floor(0.0, 0.0) == 0.0


def _published(config: object, after: float) -> float:
    """Median limit the default estimator publishes on a simulated config after ``after``
    [s from the start]."""
    result = simulate(config)  # type: ignore[arg-type]
    samples = recording_samples(result, axle=config.rig.axles[0])  # type: ignore[attr-defined]
    estimator = default_estimator(LOW_WET)
    start = samples[0].stamp
    out = [o for s in samples for o in estimator.add(s) if isinstance(o, AdhesionEstimate)]
    return float(np.median([abs(o.adhesion_limit) for o in out if o.stamp - start > after]))


LOW_WET = replace(
    next(s for s in build_matrix("tune") if s.test == LOW_SLIP_CONTROL and s.surface == "wet"),
    duration=12.0,
)
"""The tune part's wet run under slip control at a quarter of s_opt, shortened."""


def test_a_run_held_low_has_a_twin_run_the_estimator_cannot_tell_from_it() -> None:
    """The twin of the wet low-slip run, simulated as a run of its own: the default
    estimator publishes limits closer than a quarter of the truths' gap, while the truths
    differ by more than 10 %; so it misses one of them by more than the run's floor
    says it must, and that floor is above the 5 % error target."""
    config = LOW_WET.config()
    readings_run = simulate(config)
    samples = recording_samples(readings_run, axle=config.rig.axles[0])
    truth = {k: np.asarray(readings_run.truth[k], float) for k in ("t", "s", "mu_max")}
    readings = list(default_estimator(LOW_WET).measurements(samples, config.rig.axles[0]))
    stamps = np.array([m.stamp for m in readings])
    scored_from = float(stamps[0]) + 4.0
    floors = run_floor(LOW_WET, readings, truth, stamps, scored_from)
    assert np.isnan(floors.error[stamps < scored_from]).all()
    assert np.nanmedian(floors.error) > 0.05
    assert np.nanmedian(floors.sigma) > np.nanmedian(floors.error) / 2.0

    patch = build_contact(config).patch
    s_true = np.abs(np.interp(stamps, truth["t"], truth["s"]))  # every reading of the run
    var = np.array([m.adhesion_var for m in readings])
    twins = twin_range(config.contaminated, patch, config.speed.initial, s_true, var)
    law = {k: twins.highest[k] for k in ("mu0", "A", "B")}
    twin = SurfaceCondition("polach_exponential", law, twins.highest["k_A"], twins.highest["k_S"])
    twin_config = replace(config, contaminated=twin)  # the band is wet throughout
    truths = [
        float(np.median(c.limit(config.speed.initial, WET, 0.0)[0]))
        for c in (build_contact(config), build_contact(twin_config))
    ]
    assert truths[1] / truths[0] > 1.10
    published = [_published(c, 6.0) for c in (config, twin_config)]
    assert abs(published[1] - published[0]) < 0.25 * (truths[1] - truths[0])
