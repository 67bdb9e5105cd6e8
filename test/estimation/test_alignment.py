"""InputAligner: alignment on header.stamp, hold, staleness, bad and late samples."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheel_rail_adhesion.estimation.alignment import InputAligner
from wheel_rail_adhesion.estimation.samples import BRAKE_TORQUE, VEHICLE_SPEED, WHEEL_SPEED, Sample


def wheel(t: float, v: float = 70.0, axle: str = "a1") -> Sample:
    return Sample(t, WHEEL_SPEED, axle, v)


def speed(t: float, v: float) -> Sample:
    return Sample(t, VEHICLE_SPEED, None, v)


def torque(t: float, v: float, axle: str = "a1") -> Sample:
    return Sample(t, BRAKE_TORQUE, axle, v)


def feed(aligner: InputAligner, samples: list[Sample]) -> list:
    out = []
    for s in samples:
        out.extend(aligner.add(s).aligned)
    return out


def test_interpolates_slower_channels_at_the_wheel_speed_stamp() -> None:
    al = InputAligner(["a1"], alignment_delay=0.03)
    out = feed(
        al,
        [
            speed(0.0, 30.0),
            torque(0.0, 100.0),
            wheel(0.004),
            torque(0.005, 200.0),
            speed(0.01, 31.0),
        ],
    )
    assert len(out) == 1
    a = out[0]
    assert a.stamp == 0.004 and a.wheel_speed == 70.0
    assert a.vehicle_speed == pytest.approx(30.4)
    assert a.brake_torque == pytest.approx(180.0)
    assert a.stale == ()


def test_arrival_order_does_not_change_the_result() -> None:
    samples = [
        speed(0.0, 30.0),
        torque(0.0, 100.0),
        wheel(0.004),
        torque(0.005, 200.0),
        speed(0.01, 31.0),
        wheel(0.009),
        torque(0.011, 300.0),
        speed(0.02, 32.0),
    ]
    reordered = [samples[i] for i in (2, 0, 1, 5, 3, 4, 7, 6)]
    first = feed(InputAligner(["a1"]), samples)
    second = feed(InputAligner(["a1"]), reordered)
    assert first == second and len(first) == 2


def test_holds_after_the_alignment_delay_and_flags_stale() -> None:
    al = InputAligner(["a1"], alignment_delay=0.03, stale_timeout=0.2)
    out = feed(al, [speed(0.0, 30.0), torque(0.0, 100.0), wheel(0.01)])
    assert out == []  # waits for later V and T_b
    out = feed(al, [wheel(0.02), wheel(0.045)])  # data clock passes 0.01 + delay
    assert [a.stamp for a in out] == [0.01]
    assert out[0].vehicle_speed == 30.0 and out[0].stale == ()
    out = feed(al, [wheel(0.5)])  # 0.5 s without V or T_b: stale
    # the earlier ones are released, held from V and T_b at 0.0 s (within the timeout)
    assert [(a.stamp, a.vehicle_speed, a.brake_torque, a.stale) for a in out] == [
        (0.02, 30.0, 100.0, ()),
        (0.045, 30.0, 100.0, ()),
    ]
    late = feed(al, [wheel(0.6)])
    assert [a.stamp for a in late] == [0.5]
    assert set(late[0].stale) == {VEHICLE_SPEED, BRAKE_TORQUE}


@pytest.mark.parametrize(
    ("sample", "reason"),
    [
        (Sample(0.1, WHEEL_SPEED, "nope", 1.0), "unknown_axle"),
        (Sample(0.1, WHEEL_SPEED, "a1", math.nan), "non_finite"),
        (Sample(math.inf, VEHICLE_SPEED, None, 1.0), "non_finite"),
        (Sample(0.1, "pressure", "a1", 1.0), "unknown_channel"),
    ],
)
def test_rejects_bad_samples_with_a_reason(sample: Sample, reason: str) -> None:
    assert InputAligner(["a1"]).add(sample).rejected == reason


def test_duplicate_and_out_of_order_wheel_speed() -> None:
    al = InputAligner(["a1"])
    feed(
        al, [speed(0.0, 30.0), torque(0.0, 1.0), wheel(0.01), speed(0.02, 30.0), torque(0.02, 1.0)]
    )
    assert al.add(wheel(0.01)).rejected == "out_of_order"  # already emitted
    assert al.add(speed(0.02, 30.0)).rejected == "duplicate_stamp"
    assert al.add(wheel(0.005)).rejected == "out_of_order"


def test_backward_jump_resets_instead_of_rejecting_forever() -> None:
    al = InputAligner(["a1"], backward_jump=1.0)
    feed(
        al,
        [
            speed(100.0, 30.0),
            torque(100.0, 1.0),
            wheel(100.01),
            speed(100.02, 30.0),
            torque(100.02, 1.0),
        ],
    )
    assert al.add(speed(0.0, 30.0)).rejected == "stale_stamp"  # one bad stamp: refused
    assert al.add(torque(0.0, 2.0)).rejected == "stale_stamp"
    result = al.add(wheel(0.005))  # the third in a row: the bag looped
    assert result.reset and result.rejected is None
    out = feed(al, [speed(0.0, 30.0), torque(0.0, 2.0), speed(0.02, 30.0), torque(0.02, 2.0)])
    assert [a.stamp for a in out] == [0.005]


def test_a_single_old_stamp_does_not_reset() -> None:
    al = InputAligner(["a1"], backward_jump=1.0)
    feed(al, [speed(100.0, 30.0), torque(100.0, 1.0), wheel(100.01)])
    assert al.add(torque(3.0, 5.0)).rejected == "stale_stamp"
    out = feed(al, [speed(100.02, 30.0), torque(100.02, 1.0)])
    assert [a.stamp for a in out] == [100.01] and out[0].brake_torque == 1.0


def test_a_flood_of_one_stale_message_does_not_reset() -> None:
    """A backlog of one repeated message far behind the clock is no restarted clock."""
    al = InputAligner(["a1"], backward_jump=1.0)
    feed(al, [speed(100.0, 30.0), torque(100.0, 1.0), wheel(100.01)])
    results = [al.add(wheel(98.0)) for _ in range(50)]
    assert {r.rejected for r in results} == {"stale_stamp"}
    assert not any(r.reset for r in results)
    out = feed(al, [speed(100.02, 30.0), torque(100.02, 1.0)])
    assert [a.stamp for a in out] == [100.01]


def test_one_channel_lagging_far_behind_does_not_reset() -> None:
    """A wheel-speed backlog delivered late (> backward_jump behind the other channels) is
    refused sample by sample, never taken for a restarted clock."""
    al = InputAligner(["a1"], backward_jump=1.0)
    feed(al, [speed(100.0, 30.0), torque(100.0, 1.0), wheel(100.01)])
    results = [al.add(wheel(98.0 + 0.005 * k)) for k in range(1, 40)]
    assert {r.rejected for r in results} == {"stale_stamp"}
    assert not any(r.reset for r in results)


def test_two_channels_delivered_late_while_the_third_runs_on_do_not_reset() -> None:
    """A consumer's backlog: wheel speed and brake torque arrive interleaved more than
    backward_jump behind the vehicle speed, which keeps coming at the clock. Refused as
    stale, never a restarted clock; once the vehicle speed comes from behind too, it is."""
    al = InputAligner(["a1"], backward_jump=1.0)
    feed(al, [speed(100.0, 30.0), torque(100.0, 1.0), wheel(100.01)])
    results = []
    for k in range(1, 40):
        results += [al.add(wheel(98.0 + 0.005 * k)), al.add(torque(98.0 + 0.005 * k, 1.0))]
        if k % 8 == 0:
            al.add(speed(100.0 + 0.01 * k, 30.0))
    assert {r.rejected for r in results} == {"stale_stamp"}
    assert not any(r.reset for r in results)
    looped = [al.add(s) for s in (wheel(0.005), torque(0.005, 1.0), speed(0.006, 30.0))]
    assert [r.reset for r in looped] == [False, False, True]


def test_vehicle_speed_serves_every_axle() -> None:
    al = InputAligner(["a1", "a2"])
    out = feed(
        al,
        [
            speed(0.0, 30.0),
            torque(0.0, 1.0, "a1"),
            torque(0.0, 2.0, "a2"),
            wheel(0.005, 70.0, "a1"),
            wheel(0.005, 71.0, "a2"),
            torque(0.01, 1.0, "a1"),
            torque(0.01, 2.0, "a2"),
            speed(0.01, 30.0),
        ],
    )
    assert sorted((a.axle, a.wheel_speed, a.brake_torque) for a in out) == [
        ("a1", 70.0, 1.0),
        ("a2", 71.0, 2.0),
    ]


def test_flush_releases_pending_samples() -> None:
    al = InputAligner(["a1"])
    feed(al, [speed(0.0, 30.0), torque(0.0, 1.0), wheel(0.01)])
    assert [a.stamp for a in al.flush()] == [0.01]


def test_a_dead_wheel_speed_sensor_holds_no_memory_for_an_hour() -> None:
    """One axle's wheel speed dead while the other channels run on for an hour of data time
    (at 5 Hz: the bound is per second of data, not per sample): the histories are trimmed
    by the data clock of the live channels, memory growth <= 1 MB per hour (tracemalloc)."""
    import tracemalloc

    al = InputAligner(["a1", "a2"])
    rate = 5.0

    def run(start: int, stop: int) -> None:
        for k in range(start, stop):
            t = k / rate
            al.add(speed(t + 0.001, 33.0))
            al.add(torque(t + 0.002, 100.0, "a1"))
            al.add(torque(t + 0.003, 100.0, "a2"))
            al.add(wheel(t + 0.004, 70.0, "a1"))  # a2's wheel speed never comes

    run(0, int(600 * rate))  # ten minutes to settle
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        run(int(600 * rate), int(3600 * rate))
        growth = tracemalloc.get_traced_memory()[0] - before
    finally:
        tracemalloc.stop()
    assert growth <= 1_000_000, f"{growth / 1e6:.2f} MB in 50 min of data"
    assert len(al._vehicle.stamps) < 100 and len(al._torque["a2"].stamps) < 100


def test_many_axles_release_exactly_what_trying_every_axle_releases() -> None:
    """Eight axles with jittered, dropped, duplicated and reordered samples, a late vehicle
    speed, a silent torque and an axle silent through the vehicle speed's gap (its last
    wheel speed is released by the others' clock alone): after each add() no axle holds
    a sample that trying it would release."""
    rng = np.random.default_rng(7)
    axles = [f"a{i}" for i in range(8)]
    samples = []
    for k in range(1500):
        t = k * 0.005
        if k % 2 == 0 and not 400 <= k < 480:  # vehicle speed at 100 Hz, a 0.4 s gap
            samples.append(speed(t + rng.normal(0, 0.001), 30.0 + 0.01 * k))
        for i, axle in enumerate(axles):
            if i == 5 and 420 <= k < 600:  # axle a5 silent while the vehicle speed is
                continue
            if rng.random() < 0.97:
                samples.append(wheel(t + rng.normal(0, 0.0015), 70.0 - 0.01 * i, axle))
            if rng.random() < 0.95 and not (i == 3 and 900 <= k < 1100):
                samples.append(torque(t + rng.normal(0, 0.0015), 100.0 * i, axle))
    order = np.arange(len(samples)) + rng.normal(0, 3.0, len(samples))  # local reordering
    stream = [samples[i] for i in np.argsort(order)]
    stream[100:100] = stream[90:95]  # duplicates
    aligner = InputAligner(axles, alignment_delay=0.02)
    released = []
    for s in stream:
        released += aligner.add(s).aligned
        # nothing is left that trying every waiting axle would release now
        assert [a for axle in axles for a in aligner._emit(axle)] == []
    assert len(released) > 0.9 * 1500 * 8
