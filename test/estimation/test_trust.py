"""The published limit checked against the data: demonstrated adhesion, a bracketed peak
and what moves it, a flagged change judged by the falling branch, the model_mismatch
status."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import chi2

from wheel_rail_adhesion.bag.diagnostics import diagnostics_message
from wheel_rail_adhesion.bag.messages import estimate_message, estimates_from_message
from wheel_rail_adhesion.estimation.after_change import (
    FALL_EXPONENT,
    FALLEN_SPREAD,
    FORGOTTEN_BOUND_SPREAD,
)
from wheel_rail_adhesion.estimation.consistency import InnovationConsistency
from wheel_rail_adhesion.estimation.demonstrated import (
    DEMONSTRATION_RUN,
    RECOVERY_MIN,
    SPEED_SENSITIVITY,
    DemonstratedAdhesion,
)
from wheel_rail_adhesion.estimation.extrapolation import EXTRAPOLATION_SPREAD, UNLOCATED_SPREAD
from wheel_rail_adhesion.estimation.limit_propagation import LimitEstimate
from wheel_rail_adhesion.estimation.measurement import ADHESION_CEILING, AdhesionMeasurement
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate
from wheel_rail_adhesion.estimation.trust import (
    EFFECT_LIFT_SPREAD,
    HEAT_SPREAD,
    MOVED_DRIFT,
    RECOVERY_SPREAD,
    LimitGuard,
    ageing,
    trusted_limit,
)

GATE = float(chi2.ppf(0.999, df=1))
SIGMA_MU = 1e-3
LOAD = 63765.0  # Q per contact [N] (the bundled rig's)


def measurement(t: float, s: float, mu: float, speed: float = 33.3) -> AdhesionMeasurement:
    return AdhesionMeasurement(t, "a1", speed, s, 2.5e-9, mu, SIGMA_MU**2)


def _curve(s: float) -> float:
    """A creep curve peaking at 0.3 at s = 0.01, falling beyond."""
    return 0.3 * (2.0 * s / 0.01) / (1.0 + (s / 0.01) ** 2) if s < 0.01 else 0.3 - 0.3 * s


def _sweep(
    d: DemonstratedAdhesion, creepages: np.ndarray, t0: float = 0.0, speed: float = 33.3
) -> None:
    """:func:`_curve` swept over ``creepages`` at vehicle speed ``speed`` [m/s]."""
    for i, s in enumerate(creepages):
        d.add(measurement(t0 + 0.02 * i, float(s), _curve(float(s)), speed))


def test_a_peak_is_bracketed_only_when_the_creepage_came_up_through_it() -> None:
    through = DemonstratedAdhesion(LOAD)
    _sweep(through, np.linspace(0.001, 0.3, 200))  # up the rising branch, past the peak
    assert through.bracketed
    assert through.value == pytest.approx(0.3, abs=0.01)
    # a surface that changed while the wheel slid at s = 0.17: only its falling branch
    falling = DemonstratedAdhesion(LOAD)
    _sweep(falling, np.linspace(0.17, 0.3, 60))
    assert not falling.bracketed  # its highest point (s = 0.17) is no peak
    assert falling.value < 0.26


def test_a_falling_branch_that_rises_again_lifts_the_bracketed_peak() -> None:
    """Past a bracketed peak the rails transmit 25 % more at the same creepage (the
    sliding cleaned the surface): the peak is lifted by as much and sigma carries
    RECOVERY_SPREAD times the rise (the peak may have risen more than the branch); a rise
    within RECOVERY_MIN (noise, a lagging channel) changes nothing."""
    lim = LimitEstimate(0.28, 0.01, 0.01, 0.001)
    consistency = InnovationConsistency(GATE)
    for rise, lifted in ((1.25, True), (1.0 + 0.5 * RECOVERY_MIN, False)):
        d = DemonstratedAdhesion(LOAD)
        _sweep(d, np.linspace(0.001, 0.3, 200))
        before = trusted_limit(lim, d, consistency).limit
        assert d.bracketed and d.recovery == 1.0
        for i in range(20):  # held at s = 0.3, the surface improved by ``rise``
            d.add(measurement(10.0 + 0.02 * i, 0.3, rise * (0.3 - 0.3 * 0.3)))
        after = trusted_limit(lim, d, consistency).limit
        if lifted:
            assert d.recovery == pytest.approx(rise, rel=0.05)
            assert after.adhesion_limit == pytest.approx(rise * before.adhesion_limit, rel=0.05)
            spread = RECOVERY_SPREAD * (d.recovery - 1.0) * after.adhesion_limit
            assert after.adhesion_limit_std >= spread
            rest = (after.adhesion_limit_std**2 - spread**2) / after.adhesion_limit**2
            assert rest < 1.5 * (before.adhesion_limit_std / before.adhesion_limit) ** 2
        else:
            assert d.recovery == 1.0
            assert after.adhesion_limit == before.adhesion_limit


def test_a_falling_branch_higher_on_the_way_back_down_lifts_the_bracketed_peak() -> None:
    """Swept up past the peak to s = 0.3 and back down to 0.2: a branch 15 % higher than
    it was at the same creepages on the way up (cleaned while the wheel slid) lifts the
    peak by as much, less the readings' 2-sigma edges; the same branch again changes
    nothing (a stationary branch is higher at a smaller creepage, which alone is no
    rise)."""
    for rise in (1.15, 1.0):
        d = DemonstratedAdhesion(LOAD)
        _sweep(d, np.linspace(0.001, 0.3, 200))
        assert d.bracketed and d.recovery == 1.0
        for i, s in enumerate(np.linspace(0.3, 0.2, 50)):
            d.add(measurement(10.0 + 0.02 * i, float(s), rise * _curve(float(s))))
        assert d.bracketed
        assert rise - 0.04 <= d.recovery <= rise


def test_a_creepage_scattered_by_noise_has_not_been_beyond_where_it_is_held() -> None:
    """Slip control at s = 0.008 with sigma_s = 0.001: single readings reach 0.011, past
    a model s_opt of 0.0105, but the creepage surely reached stays below it, so the limit
    keeps its extrapolation spread; and the scatter does not bracket the peak."""
    g = LimitGuard(GATE, LOAD)
    rng = np.random.default_rng(3)
    for i in range(500):
        s = 0.008 + 0.001 * float(rng.standard_normal())
        mu = 0.30 * s / 0.008 * (1.0 - 0.1 * (s - 0.008) / 0.008)  # falls beyond 0.008
        m = AdhesionMeasurement(0.02 * i, "a1", 33.3, s, 1e-6, mu, SIGMA_MU**2)
        g.observe(m, 1.0, False)
    assert g.peak_creepage_seen < 0.008
    assert not g.demonstrated.bracketed
    lim = LimitEstimate(0.31, 0.002, 0.0105, 0.001)
    assert g.publish(lim).limit.adhesion_limit_std > 3.0 * lim.adhesion_limit_std


def _bracketed_then_held(factor: float, hold: float = 2.0) -> DemonstratedAdhesion:
    """Swept up past the peak to s = 0.3 by t = 4 s, then held there for ``hold`` s on
    a surface that transmits ``factor`` times what it did."""
    d = DemonstratedAdhesion(LOAD)
    _sweep(d, np.linspace(0.001, 0.3, 200))
    assert d.bracketed
    for i in range(int(hold / 0.02)):
        d.add(measurement(4.0 + 0.02 * i, 0.3, factor * (0.3 - 0.3 * 0.3)))
    return d


def test_a_falling_branch_that_falls_at_the_same_creepage_lowers_the_bracketed_peak() -> None:
    """Held at s = 0.3, the rails transmit 12 % less than when the creepage first got
    there (frictional heating): the bracketed peak comes down by about as much, and sigma
    carries the fall; on a stationary surface the peak stays."""
    lim = LimitEstimate(0.28, 0.01, 0.01, 0.001)
    consistency = InnovationConsistency(GATE)
    steady = trusted_limit(lim, _bracketed_then_held(1.0), consistency).limit
    heated = _bracketed_then_held(0.88)
    fallen = trusted_limit(lim, heated, consistency).limit
    # at least the fall, less the 2 + 2 measurement sigmas it must show (0.004 / 0.21)
    assert 0.88 <= heated.decline <= 0.88 + 4.0 * SIGMA_MU / 0.21 + 1e-3
    assert fallen.adhesion_limit == pytest.approx(heated.decline * steady.adhesion_limit)
    assert fallen.adhesion_limit_std >= (1.0 - heated.decline) * fallen.adhesion_limit


def test_a_stationary_falling_branch_knows_the_peak_as_well_as_its_reference_did() -> None:
    """The hold at s = 0.3 shows the surface as it was when the creepage first reached
    0.3, not as it was at the peak: the bracket's age stays what it was then (the sweep
    from the peak's creepage up to 0.3 went unobserved), it neither restarts nor grows."""
    short, long = _bracketed_then_held(1.0, hold=1.0), _bracketed_then_held(1.0, hold=3.0)
    assert short.decline == long.decline == 1.0
    age_short = short.stamp - short.shown_at
    age_long = long.stamp - long.shown_at
    assert age_short == pytest.approx(age_long, abs=0.05)
    assert 2.0 < age_short < 4.0  # the bound was last shown near s = 0.0125, at t ~ 0.1 s
    # the heating likewise: known as far as it had risen when s first reached 0.3, while
    # the heat state itself goes on rising towards the power held there
    assert short.heat_rise() == pytest.approx(long.heat_rise(), rel=0.05)
    assert long.heat > 1.05 * short.heat  # 2 s more of the power at s = 0.3


def test_a_bracket_ages_with_the_heating_since_it_was_shown() -> None:
    """The same sweep past the peak, in the same time, at 20 and at 60 m/s: the faster
    wheel put three times the frictional power into the contact, its heat state rose three
    times as much, and the bracket's sigma carries the difference (HEAT_SPREAD, per watt);
    the time drift is the same."""
    slow, fast = DemonstratedAdhesion(LOAD), DemonstratedAdhesion(LOAD)
    creepages = np.linspace(0.001, 0.3, 200)
    _sweep(slow, creepages, speed=20.0)
    _sweep(fast, creepages, speed=60.0)
    assert slow.bracketed and fast.bracketed
    assert slow.heat_rise() > 1e4  # [W]: ~0.21 * 63.8 kN * 0.3 * 20 m/s at the end, lagged
    assert fast.heat_rise() == pytest.approx(3.0 * slow.heat_rise())
    lim = LimitEstimate(0.28, 0.01, 0.01, 0.001)
    consistency = InnovationConsistency(GATE)
    sigma_slow = trusted_limit(lim, slow, consistency).limit
    sigma_fast = trusted_limit(lim, fast, consistency).limit
    assert sigma_fast.adhesion_limit == sigma_slow.adhesion_limit
    extra = HEAT_SPREAD**2 * (fast.heat_rise() ** 2 - slow.heat_rise() ** 2)
    extra *= sigma_fast.adhesion_limit**2
    gained = sigma_fast.adhesion_limit_std**2 - sigma_slow.adhesion_limit_std**2
    assert gained == pytest.approx(extra, rel=1e-6)


def test_a_bracket_held_while_the_vehicle_slows_carries_the_speed_in_sigma() -> None:
    """The same sweep past the peak, then 1 s at s = 0.3 at the sweep's speed or while the
    vehicle slows by 20 % (a braking test): the bracket holds in both, and the slowing one's
    sigma carries SPEED_SENSITIVITY of the log of the speed change on top (less the heat
    spread of the slower sliding)."""
    held, slowed = DemonstratedAdhesion(LOAD), DemonstratedAdhesion(LOAD)
    creepages = np.linspace(0.001, 0.3, 200)
    _sweep(held, creepages)
    _sweep(slowed, creepages)
    for i, factor in enumerate(np.linspace(1.0, 0.8, 50)):
        t, mu = 4.0 + 0.02 * i, _curve(0.3)
        held.add(measurement(t, 0.3, mu))
        slowed.add(measurement(t, 0.3, mu, speed=33.3 * float(factor)))
    assert held.bracketed and slowed.bracketed
    assert slowed.speed_spread() == pytest.approx(SPEED_SENSITIVITY * abs(math.log(0.8)))
    lim = LimitEstimate(0.28, 0.01, 0.01, 0.001)
    consistency = InnovationConsistency(GATE)
    steady = trusted_limit(lim, held, consistency).limit
    braked = trusted_limit(lim, slowed, consistency).limit
    assert braked.adhesion_limit == steady.adhesion_limit
    gained = braked.adhesion_limit_std**2 - steady.adhesion_limit_std**2
    heat = HEAT_SPREAD**2 * (slowed.heat_rise() ** 2 - held.heat_rise() ** 2)  # slower: less
    expected = (slowed.speed_spread() ** 2 + heat) * braked.adhesion_limit**2
    assert gained == pytest.approx(expected, rel=1e-6)
    assert gained > 0.5 * (slowed.speed_spread() * braked.adhesion_limit) ** 2


def _guard_past_the_peak() -> LimitGuard:
    """A guard that saw :func:`_curve` swept up past its peak to s = 0.3 by t = 4 s."""
    g = LimitGuard(GATE, LOAD)
    for i, s in enumerate(np.linspace(0.001, 0.3, 200)):
        g.observe(measurement(0.02 * i, float(s), _curve(float(s))), 1.0, False)
    return g


def _hold(g: LimitGuard, mu: float, scale: float = 1.0) -> None:
    """1 s at s = 0.3 from t = 4 s, the rails transmitting ``mu`` under the effects'
    friction ``scale``."""
    for i in range(50):
        g.observe(measurement(4.0 + 0.02 * i, 0.3, mu), 1.0, False, scale)


def test_a_falling_branch_risen_above_the_peak_leaves_the_new_peak_unlocated() -> None:
    """Held at s = 0.3 past a bracketed peak of 0.3, the rails come to transmit 0.32 (the
    sliding cleaned the surface): the bound rises to it, but the new surface's peak lies
    at a creepage not seen since, so the limit carries UNLOCATED_SPREAD until the creepage
    has come down past the new peak: a flat falling branch does not locate it, nor does
    one that falls short of the bound while the creepage is still above the old peak's
    (a cleaned surface that takes the water back as the wheel comes down falls short
    there too); falling short below the old peak's creepage does."""
    g = _guard_past_the_peak()
    assert g.demonstrated.bracketed and not g.demonstrated.peak_unlocated
    _hold(g, 0.32)
    lim = LimitEstimate(0.33, 0.005, 0.2, 0.01)
    assert g.demonstrated.peak_unlocated and not g.demonstrated.bracketed
    assert g.publish(lim).limit.adhesion_limit_std >= UNLOCATED_SPREAD * 0.33
    for i, s in enumerate(np.linspace(0.3, 0.2, 25)):  # back down a flat falling branch
        g.observe(measurement(5.0 + 0.02 * i, float(s), 0.32), 1.0, False)
    assert g.demonstrated.peak_unlocated  # below the bound's creepage, as high as it

    def down(t0: float, creepages: np.ndarray) -> None:
        for i, s in enumerate(creepages):
            mu = 0.32 - 0.5 * max(0.15 - float(s), 0.0)
            g.observe(measurement(t0 + 0.02 * i, float(s), mu), 1.0, False)

    down(5.5, np.linspace(0.2, 0.02, 50))  # short of the bound, above the old peak's s
    assert g.demonstrated.peak_unlocated
    down(6.5, np.linspace(0.02, 0.005, 20))  # on down, past the old peak's creepage
    assert not g.demonstrated.peak_unlocated
    assert g.publish(lim).limit.adhesion_limit_std < 0.1 * 0.33


def test_a_surface_seen_to_move_ages_while_the_creepage_does_not_probe_the_peak() -> None:
    """Cleaned while held past its peak (the bound risen past the bracketed peak), then
    released to roll at s = 0.001 for 4 s: nothing shows the peak, and the surface was seen
    to move, so sigma grows at MOVED_DRIFT per sqrt(s) since the creepage was last at half
    the model's s_opt (the second released sample still holds s = 0.3 among its last
    three); besides, the model's gap to the bound's aged lower edge grows (ageing). A guard
    on a surface never seen to move does not age so."""
    lim = LimitEstimate(0.33, 0.005, 0.02, 0.001)
    moved = _guard_past_the_peak()
    _hold(moved, 0.32)
    quiet = LimitGuard(GATE, LOAD)  # rolling below the peak all along
    stds: dict[str, list[float]] = {"moved": [], "quiet": []}
    gaps = []  # the model's gap to the moved surface's aged edge
    for name, g in (("moved", moved), ("quiet", quiet)):
        for i in range(200):
            g.observe(measurement(5.0 + 0.02 * i, 0.001, 0.02), 1.0, False)
            stds[name].append(g.publish(lim).limit.adhesion_limit_std)
            d = g.demonstrated
            gaps.append(lim.adhesion_limit - d.value * (1.0 - 2.0 * ageing(d)))
    assert not moved.demonstrated.bracketed
    probed, early, late = 5.02, 5.04, 5.0 + 0.02 * 199  # [s]
    grown = MOVED_DRIFT**2 * ((late - probed) - (early - probed)) * lim.adhesion_limit**2
    aged = EXTRAPOLATION_SPREAD**2 * (gaps[199] ** 2 - gaps[2] ** 2)
    assert aged > 0.0
    growth = stds["moved"][-1] ** 2 - stds["moved"][2] ** 2
    assert growth == pytest.approx(grown + aged, rel=1e-6)
    assert grown >= 0.015**2 * (late - early) * lim.adhesion_limit**2  # sigma did grow
    assert stds["quiet"][-1] == pytest.approx(stds["quiet"][2], rel=1e-9)


def test_a_bracketed_peak_follows_the_friction_scale_of_the_effects() -> None:
    """Bracketed under an effect's friction scale 1, the peak is held on the base curve:
    once the effect (cleaning) scales the friction by 1.5, what the rails transmit at
    s = 0.3 is 1.5 times the old falling branch, no rise of the base curve, and the
    published peak is the bracket times 1.5. Before the rails show the curve under the
    new scale, the lift is the model's alone: the limit stays the bracket and sigma carries
    the lift (the lifted peak 1 sigma above); a fall of the scale is published at once."""
    g = _guard_past_the_peak()
    assert g.demonstrated.bracketed
    lim = LimitEstimate(0.28, 0.005, 0.01, 0.001)
    bracket = g.publish(lim, 1.0).limit
    fall = 0.8
    fallen = g.publish(LimitEstimate(fall * 0.28, fall * 0.005, 0.01, 0.001), fall).limit
    assert fallen.adhesion_limit == pytest.approx(fall * bracket.adhesion_limit)
    assert fallen.adhesion_limit_std >= EFFECT_LIFT_SPREAD * (1.0 - fall) * fallen.adhesion_limit
    scale = 1.5
    said = g.publish(LimitEstimate(scale * 0.28, scale * 0.005, 0.01, 0.001), scale).limit
    assert said.adhesion_limit == pytest.approx(bracket.adhesion_limit)
    # no data under the new scale yet: the lift is the effect model's word, sigma carries it
    lifted = EFFECT_LIFT_SPREAD * (scale - 1.0) * said.adhesion_limit
    assert said.adhesion_limit_std >= lifted
    assert said.adhesion_limit + said.adhesion_limit_std >= scale * bracket.adhesion_limit
    _hold(g, scale * _curve(0.3), scale)
    assert g.demonstrated.bracketed and not g.demonstrated.peak_unlocated
    scaled = g.publish(LimitEstimate(scale * 0.28, scale * 0.005, 0.01, 0.001), scale).limit
    assert scaled.adhesion_limit == pytest.approx(scale * bracket.adhesion_limit, rel=1e-3)
    assert scale * bracket.adhesion_limit_std <= scaled.adhesion_limit_std < lifted  # shown
    unscaled = _guard_past_the_peak()  # the same data with the scale unknown: a rise, unlocated
    _hold(unscaled, scale * _curve(0.3))
    assert unscaled.demonstrated.peak_unlocated


def _bracketed_and_held() -> LimitGuard:
    """:func:`_curve` swept up past its peak to s = 0.3 by t = 4 s, then held there 1 s."""
    g = _guard_past_the_peak()
    _hold(g, _curve(0.3))
    assert g.demonstrated.bracketed
    return g


@pytest.mark.parametrize(("factor", "s"), [(1.0, 0.3), (1.3, 0.3), (0.6, 0.3), (1.3, 0.2)])
def test_a_change_flagged_beyond_a_bracketed_peak_is_judged_by_the_falling_branch(
    factor: float, s: float
) -> None:
    """A change flagged at s = 0.3, past a bracketed peak of 0.3, on a falling branch that
    then transmits ``factor`` times what it did: as much (a false flag: the peak stays),
    30 % more (the peak rises by as much, sigma carries the rise) or 40 % less (the
    surface is forgotten; the limit is held at the fallen peak, the old one times 0.6 to
    FALL_EXPONENT, where the model lies above its 2-sigma band). A rise while the creepage
    came down to ``s`` = 0.2 cannot tell: forgotten too, but sigma reaches the forgotten
    bound until the creepage has come down to it. Until the verdict, sigma carries the
    move."""
    g = _bracketed_and_held()
    lim = LimitEstimate(0.28, 0.005, 0.01, 0.001)
    before = g.publish(lim).limit
    for i in range(DEMONSTRATION_RUN):
        g.observe(measurement(5.0 + 0.02 * i, s, factor * _curve(0.3)), 1.0, i == 0)
        if i < DEMONSTRATION_RUN - 1:  # not yet judged
            pending = g.publish(lim).limit
            assert g.demonstrated.bracketed
            assert pending.adhesion_limit == before.adhesion_limit
            move = abs(factor - 1.0) * pending.adhesion_limit
            assert pending.adhesion_limit_std >= max(move, before.adhesion_limit_std)
    after = g.publish(lim).limit
    if factor == 1.0:
        assert g.demonstrated.bracketed
        assert after.adhesion_limit == before.adhesion_limit
        assert after.adhesion_limit_std == pytest.approx(before.adhesion_limit_std, rel=0.1)
    elif factor > 1.0 and s == 0.3:
        assert g.demonstrated.bracketed
        assert after.adhesion_limit == pytest.approx(factor * before.adhesion_limit, rel=0.02)
        assert after.adhesion_limit_std >= (factor - 1.0) * before.adhesion_limit
    else:
        assert not g.demonstrated.bracketed
        assert g.demonstrated.value < 0.3
        if s < 0.3:
            assert after.adhesion_limit == pytest.approx(lim.adhesion_limit)
        else:  # fell: the model lies above the fallen peak's band, held there
            fallen = factor**FALL_EXPONENT * before.adhesion_limit
            assert after.adhesion_limit == pytest.approx(fallen, rel=0.02)
            spread = FALLEN_SPREAD * abs(math.log(factor))
            assert after.adhesion_limit_std == pytest.approx(spread * after.adhesion_limit)
            inside = LimitEstimate(0.9 * fallen * math.exp(2.0 * spread), 0.005, 0.01, 0.001)
            assert g.publish(inside).limit.adhesion_limit == pytest.approx(inside.adhesion_limit)
        low = LimitEstimate(0.15, 0.005, 0.01, 0.001)  # a model far below the old peak
        gap = before.adhesion_limit - low.adhesion_limit  # up to the forgotten bound, about
        held = g.publish(low).limit.adhesion_limit_std
        fresh = LimitGuard(GATE, LOAD).publish(low).limit.adhesion_limit_std  # nothing known
        if s < 0.3:  # unknown: the bound stays in sigma until the creepage comes down to it
            assert held**2 >= fresh**2 + (0.9 * FORGOTTEN_BOUND_SPREAD * gap) ** 2
            for i, s_down in enumerate(np.linspace(s, 0.01, 30)):
                g.observe(measurement(6.0 + 0.02 * i, float(s_down), 0.16), 1.0, False)
            assert g.publish(low).limit.adhesion_limit_std < 0.5 * FORGOTTEN_BOUND_SPREAD * gap
        else:  # fell: the falling branch showed the surface is not as it was
            assert held == pytest.approx(fresh)
            for i, s_down in enumerate(np.linspace(s, 0.01, 30)):  # down to the old peak's
                mu = factor * _curve(float(s_down))
                g.observe(measurement(6.0 + 0.02 * i, float(s_down), mu), 1.0, False)
            assert g.publish(lim).limit.adhesion_limit == pytest.approx(lim.adhesion_limit)


def test_a_change_flagged_before_any_bracket_forgets_at_once() -> None:
    """At braking onset nothing brackets a peak: a flag forgets the surface at once."""
    g = LimitGuard(GATE, LOAD)
    for i in range(20):
        g.observe(measurement(0.02 * i, 0.002, 0.1), 1.0, False)
    assert g.demonstrated.value > 0.09 and not g.demonstrated.bracketed
    g.observe(measurement(0.5, 0.002, 0.1), 50.0, True)
    assert g.demonstrated.value == 0.0


def _released_and_flagged() -> tuple[LimitGuard, float]:
    """:func:`_bracketed_and_held`, released down the curve to s = 0.002 by t = 6 s and a
    change flagged there: the guard, and the bound it had before the flag [-]."""
    g = _bracketed_and_held()
    for i, s in enumerate(np.geomspace(0.3, 0.002, 50)):  # the release
        g.observe(measurement(5.0 + 0.02 * i, float(s), _curve(float(s))), 1.0, False)
    bound = g.demonstrated.value
    for i in range(DEMONSTRATION_RUN):
        g.observe(measurement(6.0 + 0.02 * i, 0.002, _curve(0.002)), 50.0, i == 0)
    return g, bound


def test_a_change_flagged_on_the_rising_branch_keeps_the_forgotten_bound_in_sigma() -> None:
    """Past a peak of 0.3 and released to s = 0.002, a change is flagged: forgotten, but the
    rising branch tells the friction little, so until the creepage is back up at the old
    bound's, the published sigma reaches the bound (FORGOTTEN_BOUND_SPREAD of the gap).
    A change flagged where the bound was shown (a slip controller's creepage) forgets it
    all."""
    g, bound = _released_and_flagged()
    assert g.demonstrated.value < 0.5 * bound  # forgotten
    lim = LimitEstimate(0.12, 0.004, 0.003, 0.001)  # a model re-opened on the rising branch
    held = g.publish(lim).limit
    assert held.adhesion_limit == pytest.approx(0.12)
    assert held.adhesion_limit_std >= FORGOTTEN_BOUND_SPREAD * (bound - 0.12)
    assert held.adhesion_limit + 2.0 * held.adhesion_limit_std > bound
    for i, s in enumerate(np.linspace(0.002, 0.01, 20)):  # applied again, up to the peak
        g.observe(measurement(6.5 + 0.02 * i, float(s), _curve(float(s))), 1.0, False)
    assert g.publish(lim).limit.adhesion_limit_std < 0.5 * FORGOTTEN_BOUND_SPREAD * bound
    controlled = LimitGuard(GATE, LOAD)  # a slip controller holding s = 0.003
    for i in range(20):
        controlled.observe(measurement(0.02 * i, 0.003, 0.15), 1.0, False)
    for i in range(DEMONSTRATION_RUN):
        controlled.observe(measurement(0.5 + 0.02 * i, 0.003, 0.1), 50.0, i == 0)
    assert controlled.publish(lim).limit.adhesion_limit_std < FORGOTTEN_BOUND_SPREAD * 0.03


def test_a_later_flag_does_not_settle_a_bound_an_earlier_one_forgot() -> None:
    """Released from past a peak of 0.3, a change is flagged at s = 0.002 and the old bound
    is forgotten, kept in sigma; the rails then show 0.12 at s = 0.004 and a second flag
    there forgets that bound too. The data have still not been back at the first bound's
    creepage, so sigma still reaches it (a lower bound forgotten later does not replace
    it)."""
    g, first = _released_and_flagged()
    for i in range(20):  # a lower bound shown on the new surface
        g.observe(measurement(6.2 + 0.02 * i, 0.004, 0.12), 1.0, False)
    assert 0.1 < g.demonstrated.value < 0.5 * first
    for i in range(DEMONSTRATION_RUN):  # flagged again
        g.observe(measurement(6.8 + 0.02 * i, 0.004, 0.09), 50.0, i == 0)
    lim = LimitEstimate(0.1, 0.004, 0.005, 0.001)  # a model re-opened on the rising branch
    assert g.publish(lim).limit.adhesion_limit_std >= FORGOTTEN_BOUND_SPREAD * (first - 0.1)


def test_the_extrapolation_reaches_the_bound_as_it_may_have_aged() -> None:
    """Up to s = 0.008 on a curve peaking at 0.3 at s = 0.01 (a bound of ~0.28, no
    bracket), then rolling on at s = 0.002: the longer ago the rails showed the bound, the
    further below it the model's limit of 0.35 may lie in sigma, EXTRAPOLATION_SPREAD of
    its gap to the bound's aged lower edge (the bound less twice its ageing)."""
    lim = LimitEstimate(0.35, 0.001, 0.01, 0.001)

    def after(seconds: float) -> tuple[float, float]:
        g = LimitGuard(GATE, LOAD)
        for i, s in enumerate(np.linspace(0.0005, 0.008, 100)):
            g.observe(measurement(0.02 * i, float(s), _curve(float(s))), 1.0, False)
        for i in range(int(seconds / 0.02)):
            g.observe(measurement(2.0 + 0.02 * i, 0.002, _curve(0.002)), 1.0, False)
        d = g.demonstrated
        assert not d.bracketed and d.value > 0.25
        edge = d.value * (1.0 - 2.0 * ageing(d))
        return g.publish(lim).limit.adhesion_limit_std, edge

    fresh, fresh_edge = after(0.2)
    old, old_edge = after(25.0)
    assert old_edge < fresh_edge - 0.02  # 25 s of BRACKET_DRIFT: ~9 % lower
    gaps = (lim.adhesion_limit - old_edge) ** 2 - (lim.adhesion_limit - fresh_edge) ** 2
    assert old**2 - fresh**2 == pytest.approx(EXTRAPOLATION_SPREAD**2 * gaps, rel=0.02)


def test_limit_never_below_the_demonstrated_adhesion() -> None:
    d = DemonstratedAdhesion(LOAD)
    for i in range(3):
        d.add(measurement(0.02 * i, 0.02, 0.38))
    ok = InnovationConsistency(GATE)
    near = trusted_limit(LimitEstimate(0.377, 0.005, 0.015, 0.001), d, ok)
    assert near.limit.adhesion_limit == pytest.approx(d.value)
    assert not near.mismatch  # within the model's own 2 sigma: raised, not refuted
    far = trusted_limit(LimitEstimate(0.34, 0.005, 0.015, 0.001), d, ok)
    assert far.mismatch
    assert far.limit.adhesion_limit == pytest.approx(d.value)
    gap = d.value - 0.34
    assert far.limit.adhesion_limit_std >= 0.5 * gap  # the refuted gap in sigma
    traction = trusted_limit(LimitEstimate(-0.34, 0.005, -0.015, 0.001), d, ok)
    assert traction.limit.adhesion_limit == pytest.approx(-d.value)
    above = trusted_limit(LimitEstimate(0.40, 0.005, 0.015, 0.001), d, ok)
    assert above.limit.adhesion_limit == 0.40 and not above.mismatch


def test_no_limit_is_published_beyond_what_a_contact_can_transmit() -> None:
    """A model re-opened on the rising branch can put its peak at mu = 1.4 +- 1.2; the
    published limit is that Gaussian cut to the physical range 0..ADHESION_CEILING."""
    g = LimitGuard(GATE, LOAD)
    for i in range(5):
        g.observe(measurement(0.02 * i, 0.002, 0.15), 1.0, False)
    wild = LimitEstimate(1.4, 1.2, 0.4, 0.1)
    for lim in (wild, LimitEstimate(-1.4, 1.2, -0.4, 0.1)):
        out = g.publish(lim).limit
        assert 0.15 < abs(out.adhesion_limit) < ADHESION_CEILING
        assert out.adhesion_limit_std < 0.5 * ADHESION_CEILING  # the range holds it
        assert np.sign(out.adhesion_limit) == np.sign(lim.adhesion_limit)


def test_guard_forgets_the_surface_on_a_change() -> None:
    g = LimitGuard(GATE, LOAD)
    for i in range(5):
        g.observe(measurement(0.02 * i, 0.02, 0.38), 1.0, False)
    sure = 0.02 - 2.0 * math.sqrt(2.5e-9)  # |s| - 2 sigma_s
    assert g.demonstrated.value > 0.37 and g.peak_creepage_seen == pytest.approx(sure)
    for i in range(3):
        g.observe(measurement(0.2 + 0.02 * i, 0.01, 0.1), 50.0, i == 0)
    assert g.demonstrated.value < 0.1 and g.peak_creepage_seen < 0.01


def test_model_mismatch_is_a_warning_on_diagnostics_and_reads_back() -> None:
    e = AdhesionEstimate(
        1.0, "wheelset_1", 33.3, 0.02, 0.38, 0.38, 0.02, 0.015, 0.001, "polach_exponential",
        1.0, "model_mismatch", False, -0.0035,
    )  # fmt: skip
    assert estimates_from_message(estimate_message(e)) == [e]
    diag = diagnostics_message(
        1.0, node_name="n", latest={"wheelset_1": e}, counters={}, rejected={}
    )
    (status,) = diag.status
    assert status.level == 1  # WARN
    assert status.message.startswith("model mismatch")


def test_a_surface_seen_to_rise_ages_what_the_rails_show_at_the_rate_it_moved() -> None:
    """A bracketed peak superseded, 4 s after the rails last showed it, by a bound 20 %
    higher at the peak's creepage (the sliding cleaned the surface): the surface moved at
    ln(1.2)/4 s, and the bound shown then ages at that rate in sigma (a surface at rest
    may return as fast); a rise within RECOVERY_MIN is no drift."""
    lim = LimitEstimate(0.2, 0.005, 0.01, 0.001)  # the model below the bound
    consistency = InnovationConsistency(GATE)
    for rise, moved in ((1.2, True), (1.0 + 0.5 * RECOVERY_MIN, False)):
        d = DemonstratedAdhesion(LOAD)
        _sweep(d, np.linspace(0.001, 0.3, 200))
        assert d.bracketed and d.drift_rate == 0.0
        peak, t = d.value, d.shown_at + 4.0
        for i in range(5):  # back at the peak's creepage, the rails transmit ``rise`` more
            d.add(measurement(t + 0.02 * i, 0.01, rise * 0.3))
        if not moved:
            assert d.drift_rate == 0.0
            continue
        shown = rise * 0.3 - 2.0 * SIGMA_MU  # the third of the run replaced the peak
        assert d.drift_rate == pytest.approx(math.log(shown / peak) / 4.04, rel=1e-9)
        d.add(measurement(t + 3.0, 1e-4, 0.003))  # released: 3 s at rest since then
        age = d.age_at(d.stamp)
        assert age == pytest.approx(3.0, abs=0.1)
        aged = trusted_limit(lim, d, consistency).limit
        rate, d.drift_rate = d.drift_rate, 0.0
        fresh = trusted_limit(lim, d, consistency).limit
        assert aged.adhesion_limit == fresh.adhesion_limit == pytest.approx(d.value)
        extra = aged.adhesion_limit_std**2 - fresh.adhesion_limit_std**2
        assert extra == pytest.approx((d.value * rate * age) ** 2, rel=1e-6)


def test_a_fall_to_nothing_forgets_the_surface_without_a_hold() -> None:
    """A falling branch that transmits nothing after the flag (a torque channel gone to
    zero) is a fall by any ratio: the surface is forgotten, and there is no fallen peak to
    hold the model at (its log would be undefined)."""
    g = _bracketed_and_held()
    for i in range(DEMONSTRATION_RUN):
        g.observe(measurement(5.0 + 0.02 * i, 0.3, 0.0), 1.0, i == 0)
    lim = LimitEstimate(0.28, 0.005, 0.01, 0.001)
    published = g.publish(lim).limit
    assert not g.demonstrated.bracketed
    assert math.isfinite(published.adhesion_limit_std)
    assert published.adhesion_limit == pytest.approx(lim.adhesion_limit)
