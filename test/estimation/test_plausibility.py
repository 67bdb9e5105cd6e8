"""The plausibility gate, alone and inside the estimator: glitches and far-future stamps are
refused and counted, and the limit moves by no more than 3 % through them (issue 17)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from functools import cache

import pytest
from conftest import recording_samples, rig_of, run_estimator

from wheel_rail_adhesion.estimation.estimator import AdhesionEstimate, AdhesionEstimator, Output
from wheel_rail_adhesion.estimation.measurement import SensorNoise
from wheel_rail_adhesion.estimation.plausibility import (
    FUTURE_STAMP,
    IMPLAUSIBLE_RATE,
    OUT_OF_RANGE,
    RATE_CONFIRMATION,
    REVERSE_MOTION,
    PlausibilityGate,
    PlausibilityLimits,
)
from wheel_rail_adhesion.estimation.samples import BRAKE_TORQUE, VEHICLE_SPEED, WHEEL_SPEED, Sample
from wheel_rail_adhesion.physics.wheelset import Wheelset

RECORDING = "rig_dry_120kmh"
SPAN = 10.0
"""Seconds of the recording each estimator case runs (braking is established by 5 s)."""
FAULT_AT = 6.0
"""Data time [s] after the recording's start at which a fault is injected."""
LIMIT_MOVE = 0.03
"""Largest relative move of the adhesion limit a fault may cause (issue 17's acceptance)."""
WHEELSET = Wheelset(0.46, 220.0, 63765.0, 2)


@cache
def window() -> tuple[Sample, ...]:
    samples = recording_samples(RECORDING)
    return tuple(s for s in samples if s.stamp < samples[0].stamp + SPAN)


def t0() -> float:
    return window()[0].stamp


@cache
def clean_run() -> tuple[tuple[Output, ...], dict[str, int]]:
    out, est = run_estimator(RECORDING, window())
    return tuple(out), dict(est.counters)


def clean() -> tuple[Output, ...]:
    return clean_run()[0]


def clean_surface_changes() -> int:
    return clean_run()[1].get("surface_changes", 0)


def faulted(change: Callable[[Sample], Sample]) -> tuple[list[Output], AdhesionEstimator]:
    """The window with ``change`` applied to every sample, through a fresh estimator."""
    return run_estimator(RECORDING, [change(s) for s in window()])


def limit_move(outputs: Sequence[Output], start: float) -> float:
    """Largest |mu_max/mu_max_clean - 1| over the estimates from ``start`` on, matched by
    stamp with the clean run's."""
    reference = {o.stamp: o for o in clean() if isinstance(o, AdhesionEstimate)}
    moves = [
        abs(o.adhesion_limit / reference[o.stamp].adhesion_limit - 1.0)
        for o in outputs
        if isinstance(o, AdhesionEstimate) and o.stamp >= start and o.stamp in reference
    ]
    assert len(moves) > 100, "the fault run must keep estimating"
    return max(moves)


def during(s: Sample, channel: str, start: float, length: float) -> bool:
    return s.channel == channel and t0() + start <= s.stamp < t0() + start + length


# -- the gate alone ---------------------------------------------------------------------
def gate() -> PlausibilityGate:
    return PlausibilityGate(WHEELSET, PlausibilityLimits(), SensorNoise())


def test_clean_recordings_pass_the_gate_untouched() -> None:
    for name in ("rig_dry_120kmh", "rig_wet_200kmh", "rig_dry_to_wet_160kmh"):
        g = gate()
        refused = [s for s in recording_samples(name) if g.check(s) is not None]
        assert refused == [], f"{name}: {refused[:3]}"


@pytest.mark.parametrize(
    ("sample", "reason"),
    [
        (Sample(1.0, VEHICLE_SPEED, None, 1e4), OUT_OF_RANGE),
        (Sample(1.0, VEHICLE_SPEED, None, 1e300), OUT_OF_RANGE),
        (Sample(1.0, VEHICLE_SPEED, None, -33.0), REVERSE_MOTION),
        (Sample(1.0, WHEEL_SPEED, "a", -72.0), REVERSE_MOTION),
        (Sample(1.0, WHEEL_SPEED, "a", 1e300), OUT_OF_RANGE),
        (Sample(1.0, BRAKE_TORQUE, "a", 1e300), OUT_OF_RANGE),
        (Sample(1.0, BRAKE_TORQUE, "a", 1e6), OUT_OF_RANGE),
        (Sample(1.0, BRAKE_TORQUE, "a", -2e5), OUT_OF_RANGE),
    ],
)
def test_values_outside_the_physical_range_are_refused(sample: Sample, reason: str) -> None:
    assert gate().check(sample) == reason


def test_standstill_noise_and_traction_torque_pass() -> None:
    g = gate()
    assert g.check(Sample(0.0, VEHICLE_SPEED, None, -0.2)) is None
    assert g.check(Sample(0.0, WHEEL_SPEED, "a", -0.3)) is None
    assert g.check(Sample(0.0, BRAKE_TORQUE, "a", -5000.0)) is None


def test_a_speed_glitch_is_refused_and_a_lasting_new_level_believed() -> None:
    g = gate()
    assert g.check(Sample(0.00, VEHICLE_SPEED, None, 33.0)) is None
    assert g.check(Sample(0.01, VEHICLE_SPEED, None, 40.0)) == IMPLAUSIBLE_RATE
    assert g.check(Sample(0.02, VEHICLE_SPEED, None, 33.05)) is None  # back: 5 m/s^2
    # a reconnected sensor reading a new level for longer than RATE_CONFIRMATION
    stamps = [0.03 + 0.01 * i for i in range(int(RATE_CONFIRMATION / 0.01) + 2)]
    verdicts = [g.check(Sample(t, VEHICLE_SPEED, None, 45.0)) for t in stamps]
    assert verdicts[0] == IMPLAUSIBLE_RATE and verdicts[-1] is None
    assert g.check(Sample(stamps[-1] + 0.01, VEHICLE_SPEED, None, 45.0)) is None


def test_a_torque_jump_from_braking_to_traction_is_refused_until_it_lasts() -> None:
    g = gate()
    assert g.check(Sample(0.000, BRAKE_TORQUE, "a", 2e4)) is None
    assert g.check(Sample(0.005, BRAKE_TORQUE, "a", 2.05e4)) is None  # slewing: 1e5 N m/s
    glitch = [g.check(Sample(0.01 + 0.005 * i, BRAKE_TORQUE, "a", -2e4)) for i in range(100)]
    assert set(glitch) == {IMPLAUSIBLE_RATE}  # 0.5 s of it
    assert g.check(Sample(0.515, BRAKE_TORQUE, "a", 2.1e4)) is None  # back
    assert g.check(Sample(0.52, BRAKE_TORQUE, "b", -2e4)) is None  # another axle's own track
    held = [g.check(Sample(0.52 + 0.005 * i, BRAKE_TORQUE, "a", -2e4)) for i in range(250)]
    assert held[0] == IMPLAUSIBLE_RATE and held[-1] is None  # traction held for > 1 s


def test_one_far_future_stamp_is_refused_a_confirmed_jump_believed() -> None:
    g = gate()
    assert g.check(Sample(10.0, VEHICLE_SPEED, None, 33.0)) is None
    assert g.check(Sample(1010.0, WHEEL_SPEED, "a", 72.0)) == FUTURE_STAMP
    assert g.check(Sample(10.005, WHEEL_SPEED, "a", 72.0)) is None
    flood = [g.check(Sample(2e9, WHEEL_SPEED, "a", 72.0)) for _ in range(10)]
    assert set(flood) == {FUTURE_STAMP}, "one message repeated is no jump"
    jump = [
        Sample(510.00, VEHICLE_SPEED, None, 33.0),
        Sample(510.01, WHEEL_SPEED, "a", 72.0),
        Sample(510.02, BRAKE_TORQUE, "a", 100.0),
    ]
    assert [g.check(s) for s in jump] == [FUTURE_STAMP, FUTURE_STAMP, None]
    assert g.clock == 510.02


# -- inside the estimator ----------------------------------------------------------------
def test_one_far_future_wheel_stamp_moves_the_limit_under_3_percent() -> None:
    for lead in (1000.0, 2.0**31 - 1 - t0()):
        future = Sample(t0() + FAULT_AT + lead, WHEEL_SPEED, "wheelset_1", 70.0)
        samples = sorted(window(), key=lambda s: s.stamp)  # it arrives at FAULT_AT
        i = next(k for k, s in enumerate(samples) if s.stamp >= t0() + FAULT_AT)
        est = AdhesionEstimator(rig_of(RECORDING))
        out: list[Output] = []
        for s in [*samples[:i], future, *samples[i:]]:
            out.extend(est.add(s))
        out.extend(est.flush())
        assert est.counters[FUTURE_STAMP] == 1
        assert est.counters["time_jumps"] == 0 and est.counters["stale_stamp"] == 0
        assert limit_move(out, t0() + FAULT_AT) <= LIMIT_MOVE


@pytest.mark.parametrize("value", [1e4, 1e300])
def test_a_50_ms_vehicle_speed_glitch_moves_the_limit_under_3_percent(value: float) -> None:
    out, est = faulted(
        lambda s: replace(s, value=value) if during(s, VEHICLE_SPEED, FAULT_AT, 0.05) else s
    )
    assert est.counters[OUT_OF_RANGE] == 5  # 100 Hz for 50 ms
    assert est.counters["surface_changes"] == clean_surface_changes()
    assert limit_move(out, t0() + FAULT_AT) <= LIMIT_MOVE


@pytest.mark.parametrize(
    ("value", "length", "reason"),
    [
        (1e300, 0.05, OUT_OF_RANGE),
        (1e6, 0.05, OUT_OF_RANGE),
        (-2e5, 0.5, OUT_OF_RANGE),
        (-2e4, 0.5, IMPLAUSIBLE_RATE),  # a traction torque, but not from braking in 5 ms
    ],
)
def test_a_torque_glitch_is_refused_and_leaves_the_estimate(
    value: float, length: float, reason: str
) -> None:
    out, est = faulted(
        lambda s: replace(s, value=value) if during(s, BRAKE_TORQUE, FAULT_AT, length) else s
    )
    assert est.counters[reason] == pytest.approx(200 * length, abs=1)
    assert est.counters["surface_changes"] == clean_surface_changes()
    after = t0() + FAULT_AT + length + 1.0  # the stale window (0.3 s gap) has passed
    statuses = {o.status for o in out if isinstance(o, AdhesionEstimate) and o.stamp > after}
    assert statuses == {"ok"}
    if length <= 0.05:  # a 0.5 s gap of torque data is a gap: the filter is less sure after
        assert limit_move(out, after) <= LIMIT_MOVE


def test_negative_vehicle_speed_is_invalid_not_standstill() -> None:
    _, est = faulted(
        lambda s: replace(s, value=-33.0) if during(s, VEHICLE_SPEED, FAULT_AT, 0.05) else s
    )
    assert est.counters[REVERSE_MOTION] == 5
    assert est.counters["standstill"] == 0
    assert "reverse_motion: vehicle_speed" in (est.last_rejection or "")


def test_old_and_negative_stamps_are_counted_stale_stamp() -> None:
    samples = sorted(window(), key=lambda s: s.stamp)
    i = next(k for k, s in enumerate(samples) if s.stamp >= t0() + FAULT_AT)
    est = AdhesionEstimator(rig_of(RECORDING))
    for s in [
        *samples[:i],
        Sample(samples[i].stamp - 10.0, WHEEL_SPEED, "wheelset_1", 70.0),
        Sample(-5.0, VEHICLE_SPEED, None, 33.0),
        *samples[i : i + 100],
    ]:
        est.add(s)
    assert est.counters["stale_stamp"] == 2 and est.counters["time_jumps"] == 0


def test_a_clean_run_is_untouched_by_the_gate() -> None:
    out, est = run_estimator(RECORDING, window())
    assert not any(est.counters[r] for r in (OUT_OF_RANGE, REVERSE_MOTION, IMPLAUSIBLE_RATE))
    assert est.counters[FUTURE_STAMP] == 0
    assert all(math.isfinite(o.adhesion_limit) for o in out if isinstance(o, AdhesionEstimate))


def test_stale_axles_across_topics_or_within_the_wheel_speed_topic() -> None:
    """The node judges a dead wheel-speed sensor against the other axles' wheel speeds (one
    topic: a delivery lag of that topic is no stale sensor); the replay against every
    channel (the data clock)."""
    rig = replace(rig_of(RECORDING), axles=("a1", "a2"))
    est = AdhesionEstimator(rig)
    for k in range(200):  # 1 s: a2's wheel speed dies at 0.5 s, a1's lags the others by 0.4 s
        t = k * 0.005
        est.add(Sample(t, VEHICLE_SPEED, None, 33.0))
        est.add(Sample(t, BRAKE_TORQUE, "a1", 100.0))
        est.add(Sample(t, BRAKE_TORQUE, "a2", 100.0))
        if t < 0.6:
            est.add(Sample(t, WHEEL_SPEED, "a1", 70.0))
            if t < 0.5:
                est.add(Sample(t, WHEEL_SPEED, "a2", 70.0))
    assert [s.axle for s in est.stale_axles()] == ["a1", "a2"]
    assert [s.axle for s in est.stale_axles(across_topics=False)] == []  # 0.1 s apart
    for k in range(120, 200):
        est.add(Sample(k * 0.005, WHEEL_SPEED, "a1", 70.0))
    assert [s.axle for s in est.stale_axles(across_topics=False)] == ["a2"]
