"""What the published limit may claim: the model's limit checked against the data.

The law filters give a limit and its sigma from the parameter covariance; that sigma is
honest only as long as the creep curve family fits the rig. Three checks keep the
published limit consistent with what the measurements themselves show:

- Extrapolation (:mod:`~wheel_rail_adhesion.estimation.extrapolation`): the part of the
  limit above the adhesion the rails have demonstrated (as it may have aged since they
  showed it: :func:`ageing`), and the share of the way to the model's peak the creepage
  has not yet travelled, are model extrapolation; sigma carries them. The
  creepage counts as reached where it surely was (|s| - 2 sigma_s, three in a row), not
  where its noise scattered it.
- Demonstrated adhesion (:mod:`~wheel_rail_adhesion.estimation.demonstrated`): the rails
  have transmitted |mu| - 2 sigma_mu since the last change of surface, so the peak is at
  least that — the data prove the bound. The published limit is never below it. Once the
  creepage has gone on past the bound's creepage and the adhesion fell short of it, the
  data bracket the peak (:attr:`~.demonstrated.DemonstratedAdhesion.bracketed`; and only
  if the creepage came up to the bound's from below since the last change: a surface that
  changed while the wheel slid far past its peak shows only its falling branch, whose
  highest point is no peak): the peak is the bound's measured |mu|, known to its
  measurement sigma, :data:`BRACKET_SPREAD` and an ageing spread (:data:`BRACKET_DRIFT`
  per sqrt of the time and :data:`HEAT_SPREAD` per watt the contact's heat state has
  risen since the surface was last seen: it may drift, and heat), whatever the model
  says; when the falling branch later rises at a creepage no smaller (by more than
  :data:`~.demonstrated.RECOVERY_MIN`: the surface improved, e.g. cleaned by the sliding),
  the peak is taken to have risen by as much, and sigma carries twice the rise (the peak
  may have risen more: :data:`RECOVERY_SPREAD`); when it transmits less than it did
  earlier at a creepage no smaller (the surface declined, e.g. frictional heating), the
  peak comes down by as much. A falling branch that is as high as it was confirms the
  surface as it was then: the ageing spread restarts from the age it had at that earlier
  time, so a stretch of creepage seen only once still counts. When the falling branch
  rises above the bracketed peak itself, the bound follows it, but the new surface's peak
  lies at a creepage not seen since: sigma carries the unlocated spread
  (:data:`~wheel_rail_adhesion.estimation.extrapolation.UNLOCATED_SPREAD`) until the
  creepage has come down past the new peak. A surface seen to rise so (a bound above a
  bracketed peak, by more than :data:`~.demonstrated.RECOVERY_MIN`) has moved at a rate;
  the bound or bracket shown from then on ages at that rate too
  (:attr:`~.demonstrated.DemonstratedAdhesion.drift_rate`: a cleaned surface at rest may
  return as fast). Otherwise a model limit whose 2-sigma band does not reach the bound is
  refuted, and the refuted gap goes into sigma (the peak may lie higher still). The bound
  ages with the vehicle speed too (the friction depends on the sliding speed, wet friction
  on the speed itself): sigma carries as much as Polach's peak moves with the log of the
  speed since the rails last showed it (:data:`~.demonstrated.SPEED_SENSITIVITY`); it
  restarts when the speed leaves a band of +-:data:`~.demonstrated.SPEED_BAND`, and when
  the rails, back at the creepage where they showed it, no longer transmit it (a gradual
  change no detector flags: heating, returning water).
- Innovation consistency (:mod:`~wheel_rail_adhesion.estimation.consistency`): a window
  of normalised innovations squared above the time-average NIS test's bound says the model
  does not fit; sigma is scaled by the root of the mean NIS, and comes back when the window
  fits again.

Either finding sets the estimate's status ``model_mismatch``.

A flagged change of surface forgets what the old one showed, except beyond a bracketed
peak, where the falling branch tells (:mod:`~wheel_rail_adhesion.estimation.flagged_change`):
as high as before, the flag was false and the peak stays; risen, the peak rises by as much
and sigma carries the rise (as a recovery, above); fallen, or unknown (a creepage that
came down across the flag, where the branch's own slope lifts |mu|), the surface is
forgotten; until then, sigma carries the move the readings since the flag show. What the
forgotten surface still says is :mod:`~wheel_rail_adhesion.estimation.after_change`'s: a
fallen surface's peak lies below the old one by more than the branch's fall
(:class:`~.after_change.FallenPeak`): a model above it, by more than its 2-sigma band, is
held there until the data locate the new peak. Where the data cannot tell whether the
surface changed, it is forgotten, but sigma reaches the bound it forgot until the
creepage is back at the bound's (:class:`~.after_change.ForgottenBound`): a change
flagged on the rising branch below the bound's creepage (a release, a slip controller
backing off: the adhesion there tells the friction little, and a model re-opened on it
fits a peak at the data's end), and an unknown verdict (the creepage came down across the
flag).

A surface the data have seen move (cleaned by the sliding) may go on moving once the wheel
rolls on and nothing shows the peak: while the creepage stays below half the model's s_opt,
sigma grows at :data:`MOVED_DRIFT` per sqrt of the time since it was last there.

No contact transmits more than :data:`~.measurement.ADHESION_CEILING`: a published limit
whose Gaussian reaches past it within one sigma (a model re-opened on a rising branch can
put its peak at 1.4 +- 1.3) is that Gaussian cut to the physical range
(:meth:`~.limit_propagation.LimitEstimate.below`).

With effects in the model (``analyze``'s params file) the checks run on the base curve
the law filters fit: |mu| over the effects' friction scale then, the limit times the scale
now (:meth:`LimitGuard.observe`); a move of the scale the rails have not shown since is
the effect model's word alone: a fall is published at once (the safe side), a rise only
once the rails show the curve under it, and sigma carries either
(:data:`EFFECT_LIFT_SPREAD`).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, replace

from wheel_rail_adhesion.estimation.after_change import FallenPeak, ForgottenBound
from wheel_rail_adhesion.estimation.consistency import InnovationConsistency
from wheel_rail_adhesion.estimation.demonstrated import (
    DEMONSTRATION_RUN,
    DEMONSTRATION_SIGMAS,
    RECOVERY_MIN,
    DemonstratedAdhesion,
    sure_creepage,
)
from wheel_rail_adhesion.estimation.extrapolation import widen_for_extrapolation
from wheel_rail_adhesion.estimation.flagged_change import FlaggedChange, Verdict
from wheel_rail_adhesion.estimation.limit_propagation import LimitEstimate
from wheel_rail_adhesion.estimation.measurement import ADHESION_CEILING, AdhesionMeasurement

REFUTED_SPREAD = 0.5
"""Std of the published limit per unit of the gap by which the data refuted the model's
limit [-]: the model missed by the gap, the data bound it from below only."""
BRACKET_SPREAD = 0.01
"""Relative std of a bracketed peak beyond its measurement sigma [-]: how far the true
peak may lie from the highest adhesion measured on the way through it (the sweep's step
between measurements, a drift of the surface since). Chosen on the simulated sweeps
sweep_dry_120 and sweep_no_effect (median errors 0.2-0.4 %, sigma within the sharpness target)."""
BRACKET_DRIFT = 0.009
"""Relative std a bracketed peak gains per sqrt(s) while nothing shows the surface
[1/sqrt(s)] (a random walk of the surface, as the filters' ``parameter_drift``). Where the
creepage returns to the bound's or to a falling-branch creepage seen before, the data show
the drift (the decline and the recovery); over creepages seen for the first time nothing
does. On the matrix's sweeps 2 % lifted the thermal sweeps' coverage (T25 80 -> 90 %) and
three more sweeps failed the sharpness bound; 5 % put the clean sweeps' sigma at ~10 %.
Beside the speed spread (:data:`~.demonstrated.SPEED_SENSITIVITY`), which carries a
braking test's change of speed, and the heat spread (:data:`HEAT_SPREAD`): 0.9 %, chosen on
the matrix's tune part against 1.1 % with the heating carried as 0.6 % per m of frictional
work per unit load: the clean 80 km/h sweeps' sigma within the sharpness bound (T00 5.0 %,
T51 4.7 % of the limit; 5.6 and 5.1 % with 1.1 %), the thermal sweep T25 at 93.6 %
coverage, the WSP cycling run T16 97.9 %; accept part: A36 96.4 %, A17 95.7 %, no run below
90 %. With the heat spread, T00 is at 5.6 % and T51 at 5.1 %."""
HEAT_SPREAD = 7e-7
"""Relative std a bracketed peak gains per watt the contact's heat state has risen since
the rails last showed it [1/W]
(:attr:`~.demonstrated.DemonstratedAdhesion.heat`: the frictional power per contact
|mu| Q |s| V through a first-order lag). Frictional heating lowers the friction with the
contact temperature (several hundred kelvin at large creepage: Ertz & Knothe 2002), which
follows the power the sliding wheel puts in and falls as the wheel rolls on: 0.07 % per
kW, 14 % of the limit at 200 kW (the heavy rig's 80 kN contact sliding at s = 0.3 and
230 km/h). The power carries the load per contact and the cooling, which a spread per
unit of the frictional work per unit load (the integral of |mu| |s| V dt) does not: the
matrix's dry thermal sweeps lose 0.10-0.15 % of their peak per kW of the lagged power,
0.8-1.5 % per m of that work. Chosen on the tune part with the lag's time constant
(:data:`~.demonstrated.HEAT_TIME_CONSTANT`) as the smallest of 5, 6 and 7e-7 with which
no thermal run there over-claims more often than a calibrated sigma (T38 with 6e-7: 6.4 %
of its estimates with the limit - 2 sigma above the truth). Side by side with a work
spread of 0.6 %/m (the tune part's best): coverage failures 8 -> 7 (the thermal sweeps
T25 92 -> 99 %, T38 91 -> 99 %; accept part: the heavy rig's A25 75 -> 92 %, over-claimed
24.9 -> 7.9 %), runs over-claiming 4 -> 2, sharpness failures 26 -> 28 (the clean sweeps
at 80 and 100 km/h T00 4.9 -> 5.6 %, A47 4.5 -> 5.2 % of the limit)."""
RECOVERY_SPREAD = 2.0
"""Relative std of a bracketed peak per unit of the relative rise of its falling branch
[-] (:meth:`~.demonstrated.DemonstratedAdhesion._track_recovery`). The peak is taken to have
risen as the branch did, which holds where the whole curve scales with the friction (a
cleaned surface); where the surface's falling friction changes too, the peak rises more:
between Polach's (2005) wet and dry sets on the rig's contact the peak rises by x1.78 and
the branch at s = 0.05-0.3 by x1.28-1.83, up to 2.4 times less in log terms. Chosen on the
matrix's tune part: 1.5 leaves the wet-to-dry sweep T19 at 60 % coverage, 2 brings it to
99 % (accept part: A18 68 -> 99.6 %); no other run changes."""
MOVED_DRIFT = 0.017
"""Relative std the model's limit gains per sqrt(s) while the creepage stays below
:data:`PROBE_SHARE` of the model's s_opt, on a surface the data have seen move (a falling
branch risen by more than :data:`~.demonstrated.RECOVERY_MIN`, a bound risen past a
bracketed peak: cleaned by the sliding) [1/sqrt(s)]: once the wheel rolls on, nothing
shows the peak, and such a surface goes on moving (re-contamination takes seconds:
Voltr & Lata 2015), where the filters' parameter drift is tuned on surfaces that hold.
Chosen on the matrix's tune part: 0.011 leaves the cleaning sweep T26 at 89.9 % coverage,
0.017 brings it to 94.9 % (accept part: A26 69 -> 83 %, A43 73 -> 82 %); no other run
changes."""
PROBE_SHARE = 0.5
"""Share of the model's s_opt at or beyond which the creepage probes the peak [-]: there
Polach's (2005) dry and wet curves on the rig's contact transmit 94-95 % of their peak
(80 and 300 km/h), so the rails show its level."""
EFFECT_LIFT_SPREAD = 1.0
"""Std of the published limit per unit of the relative change of the effects' friction
scale since the data last showed the curve [-]: that change is the effect model's word
alone (as a rise of the falling branch is the data's word alone: :data:`RECOVERY_SPREAD`).
A rise is not published until the rails show it, so that the band holds the lifted limit
1 sigma above; side by side on issue 13's case of cleaning and a worn wheel together, with
analyze's model.yaml (the fitted cleaning lifts the friction ~1 s before the sliding
cleaned the rig's surface): median limit error 2.55 -> 1.86 % (``make acceptance-loop``),
coverage 99.7 % and over-claimed share 0.3 % as they were."""


def ageing(demonstrated: DemonstratedAdhesion) -> float:
    """Relative std [-] what the rails showed has gained since they last showed it: the
    time (:data:`BRACKET_DRIFT`), the heating (:data:`HEAT_SPREAD`), the rate the
    surface has been seen to move at and the change of vehicle speed; 0 before any bound.

    A bracketed peak carries it in its sigma, and so does a bound published in place of a
    model limit below it (:func:`trusted_limit`); an unbracketed bound is a lower bound of
    the peak only as the surface was, so the extrapolation spread reaches down to its aged
    lower edge, the bound less twice this (:meth:`LimitGuard.publish`). Side by side on
    the matrix, against reaching the bound itself: coverage failures 6 -> 4 (a model above
    a heating surface's bound, the thermal sweep with a worn wheel T38, 56 -> 91 %; the
    cleaning sweep with speed dependence A43, 82 -> 93 %), sharpness failures 18 -> 20
    (T41 12.8 -> 17.6 %, A44 14.5 -> 15.5 % of the limit), error/sigma spread 36 -> 39
    (clean sweeps at 0.47-0.5 going to 0.37-0.40)."""
    d = demonstrated
    if not d.value > 0.0:
        return 0.0
    return math.sqrt(
        BRACKET_DRIFT**2 * d.age_at(d.stamp)
        + (HEAT_SPREAD * d.heat_rise()) ** 2
        + d.drift() ** 2
        + d.speed_spread() ** 2
    )


@dataclass(frozen=True, slots=True)
class TrustedLimit:
    """The published limit, and whether the data contradicted the model."""

    limit: LimitEstimate
    mismatch: bool


def trusted_limit(
    lim: LimitEstimate,
    demonstrated: DemonstratedAdhesion,
    consistency: InnovationConsistency,
    *,
    aged: float | None = None,
) -> TrustedLimit:
    """The model's (extrapolation-widened) limit ``lim`` made consistent with the data:
    sigma scaled by the NIS test's factor, the limit raised to the demonstrated adhesion
    when it lies below it (the gap and the bound's own sigma go into sigma). The sign of
    the limit (braking +, traction -) is kept. A bracketed peak replaces the model's limit:
    the bound's measured |mu| (the bound plus its 2 sigma), with the bracket's sigma.
    ``aged``: :func:`ageing` of ``demonstrated`` where the caller has it already."""
    if aged is None:
        aged = ageing(demonstrated)
    factor = consistency.sigma_factor
    sign = -1.0 if lim.adhesion_limit < 0 else 1.0
    if demonstrated.bracketed:
        recovery = demonstrated.recovery  # the surface improved since: by about as much
        decline = demonstrated.decline  # or it fell
        shown = demonstrated.value + DEMONSTRATION_SIGMAS * demonstrated.sigma
        peak = shown * recovery * decline
        relative = math.sqrt(
            BRACKET_SPREAD**2
            + aged**2
            + (RECOVERY_SPREAD * (recovery - 1.0)) ** 2
            + (1.0 - decline) ** 2
        )
        spread = math.hypot(DEMONSTRATION_SIGMAS * demonstrated.sigma, relative * peak)
        out = LimitEstimate(
            sign * peak, factor * spread, lim.optimal_creepage, lim.optimal_creepage_std
        )
        return TrustedLimit(out, consistency.mismatch)
    std = lim.adhesion_limit_std * factor
    value = abs(lim.adhesion_limit)
    bound = demonstrated.value
    gap = bound - value
    refuted = gap > 2.0 * std  # the model's own 2-sigma band misses the bound
    if gap > 0.0:
        value = bound
        spread = REFUTED_SPREAD * gap if refuted else 0.0
        drift = bound * aged
        std = math.sqrt(
            std**2 + spread**2 + drift**2 + (DEMONSTRATION_SIGMAS * demonstrated.sigma) ** 2
        )
    out = LimitEstimate(sign * value, std, lim.optimal_creepage, lim.optimal_creepage_std)
    return TrustedLimit(out, refuted or consistency.mismatch)


class LimitGuard:
    """The checks of one axle (module docstring): the largest creepage and the adhesion
    seen since the last change of surface, and the NIS window of the leading law filter.

    ``gate``: the filters' outlier gate on the NIS [-]; ``normal_load``: Q per contact [N]
    (the frictional power that heats the contact).
    """

    def __init__(self, gate: float, normal_load: float) -> None:
        self.demonstrated = DemonstratedAdhesion(normal_load)
        self.consistency = InnovationConsistency(gate)
        self.peak_creepage_seen = 0.0
        self._recent_creepage: deque[float] = deque(maxlen=DEMONSTRATION_RUN)
        self._flagged = FlaggedChange(DEMONSTRATION_RUN)
        self._shown_scale = 1.0  # the effects' friction scale when the data last showed it
        self._forgotten: ForgottenBound | None = None
        self._fallen: FallenPeak | None = None
        self._stamp = math.nan  # the newest measurement's [s]
        self._probed_at = math.nan  # when the creepage last probed the peak (MOVED_DRIFT) [s]
        self._moved = False  # the surface was seen to move (MOVED_DRIFT)

    def reset(self) -> None:
        """Forget everything (a time jump)."""
        self.forget_surface()
        self._probed_at, self._moved = math.nan, False
        self._flagged.reset()
        self.consistency.reset()

    def forget_surface(self) -> None:
        """Forget what the old surface showed (a change of surface)."""
        self.demonstrated.reset()
        self._forgotten = None
        self._fallen = None
        self.peak_creepage_seen = 0.0
        self._recent_creepage.clear()
        self._flagged.close()

    def observe(
        self,
        m: AdhesionMeasurement,
        nis: float,
        surface_change: bool,
        friction_scale: float = 1.0,
    ) -> None:
        """Take the measurement the filters just used and the leading filter's NIS.

        ``friction_scale`` [-]: the factor the effects put on the friction now (1 without
        effects). The data are kept on the base curve, |mu| / scale, so that what the
        rails showed under one scale bounds the peak under another by the scales' ratio
        (Polach's curve scales with f at the peak and beyond alike)."""
        self._stamp = m.stamp
        base = _on_base_curve(m, friction_scale)
        if surface_change:
            self._on_flag(m)
        self._see_creepage(m)
        if self._forgotten is not None and self._forgotten.reached(abs(m.creepage)):
            self._forgotten = None  # back at the forgotten bound's creepage: the data tell
        if self._fallen is not None and self._fallen.located(
            abs(m.creepage), self.demonstrated.bracketed
        ):
            self._fallen = None
        shown_at = self.demonstrated.shown_at
        self.demonstrated.add(base)
        verdict = self._flagged.add(m.stamp, abs(m.creepage), abs(base.adhesion))
        if verdict is not None:
            self._judge(*verdict, abs(m.creepage))
        d = self.demonstrated
        self._moved = self._moved or d.recovery > 1.0 + RECOVERY_MIN or d.peak_unlocated
        if d.shown_at != shown_at:  # NaN, never equal: also after a reset
            self._shown_scale = friction_scale  # the data showed the curve under this scale
        self.consistency.add(nis)

    def _on_flag(self, m: AdhesionMeasurement) -> None:
        """A change of surface flagged at ``m``: forgotten at once, unless the wheel slides
        beyond a bracketed peak and the falling branch can tell (module docstring); then the
        bracket stands, its trackers restarted, until :meth:`_judge`. The bound it forgets
        stays in sigma while the creepage is below its revisit band (the rising branch)."""
        d = self.demonstrated
        s = abs(m.creepage)
        if d.bracketed and d.beyond_bound(s) and self._flagged.open(m.stamp, d.falling_from):
            d.restart_tracking()
            return
        self._forget_keeping_bound(above=False)  # kept while the creepage stays below it

    def _forget_keeping_bound(self, *, above: bool) -> None:
        """Forget the surface, but keep its bound in sigma (:class:`~.after_change.ForgottenBound`)
        until the creepage reaches the bound's from ``above`` it or from below."""
        d = self.demonstrated
        forgotten = ForgottenBound(d.value, d.creepage, above) if d.value > 0.0 else None
        earlier = self._forgotten  # not yet revisited: a later flag does not settle it
        self.forget_surface()
        if earlier is not None and (forgotten is None or earlier.value > forgotten.value):
            forgotten = earlier
        self._forgotten = forgotten

    def _judge(self, verdict: Verdict, ratio: float, s: float) -> None:
        """What the falling branch said of the flagged change, with the ratio [-] of its
        adhesion after the flag to before, at creepage ``s`` [-]."""
        if verdict is Verdict.UNKNOWN:
            self._forget_keeping_bound(above=True)  # until the creepage comes down to it
        elif verdict is Verdict.FELL:
            d = self.demonstrated
            peak = (d.value + DEMONSTRATION_SIGMAS * d.sigma) * d.recovery * d.decline
            fallen = FallenPeak.across(peak, ratio, d.creepage)  # below by more than the fall
            self.forget_surface()
            self._fallen = fallen
        elif verdict is Verdict.ROSE:
            self.demonstrated.rise(ratio, s)

    def _see_creepage(self, m: AdhesionMeasurement) -> None:
        """The largest creepage surely reached: |s| - 2 sigma_s, the smallest of the last
        :data:`DEMONSTRATION_RUN` (as the demonstrated adhesion), so that the noise of the
        creepage, which scatters a held creepage past a nearby s_opt, does not count as
        having been there."""
        self._recent_creepage.append(sure_creepage(m))
        if len(self._recent_creepage) == DEMONSTRATION_RUN:
            self.peak_creepage_seen = max(self.peak_creepage_seen, min(self._recent_creepage))

    def _note_probe(self, optimal_creepage: float) -> None:
        """The creepage probes the peak now if one of the last readings surely reached
        :data:`PROBE_SHARE` of the model's s_opt ``optimal_creepage`` [-]."""
        if max(self._recent_creepage, default=0.0) >= PROBE_SHARE * abs(optimal_creepage):
            self._probed_at = self._stamp

    def _unprobed_spread(self) -> float:
        """Relative std [-] of a limit the rails have not probed since :meth:`_note_probe`,
        on a surface seen to move (:data:`MOVED_DRIFT`): 0 while bracketed (the bracket
        ages itself) and before the surface was seen to move."""
        if not self._moved or self.demonstrated.bracketed:
            return 0.0
        if not self._stamp >= self._probed_at:  # also never probed (NaN)
            return 0.0
        return MOVED_DRIFT * math.sqrt(self._stamp - self._probed_at)

    def publish(self, lim: LimitEstimate, friction_scale: float = 1.0) -> TrustedLimit:
        """The limit to publish from the model's ``lim`` (:func:`widen_for_extrapolation`,
        then :func:`trusted_limit`), checked on the base curve and scaled back by the
        effects' ``friction_scale`` [-] now, or by the scale the rails last showed the curve
        under where that is lower (:meth:`observe`; :data:`EFFECT_LIFT_SPREAD`). While a
        flagged change is judged, sigma carries the move of the falling branch across it;
        after a change flagged on the rising branch, the gap up to the bound it forgot;
        after a fall, the limit is held at the fallen peak until the data locate the new
        one; the result is cut at the adhesion ceiling."""
        d = self.demonstrated
        base = lim.scaled(1.0 / friction_scale)
        aged = ageing(d)
        edge = d.value * max(1.0 - 2.0 * aged, 0.0)  # the bound, as it may have aged
        widened = widen_for_extrapolation(base, edge, self.peak_creepage_seen, d.peak_unlocated)
        trusted = trusted_limit(widened, d, self.consistency, aged=aged)
        limit = trusted.limit if self._fallen is None else self._fallen.hold(trusted.limit, d.value)
        self._note_probe(lim.optimal_creepage)
        limit = limit.scaled(1.0, self._unprobed_spread() * abs(limit.adhesion_limit))
        lift = friction_scale / self._shown_scale - 1.0  # the effects' word alone
        scale = min(friction_scale, self._shown_scale)  # a rise waits for the rails
        pending = self._flagged.pending_move  # a flagged change not yet judged
        relative = math.hypot(EFFECT_LIFT_SPREAD * lift, pending)
        spread = relative * scale * limit.adhesion_limit
        if self._forgotten is not None:
            forgotten = self._forgotten.spread(limit.adhesion_limit) * scale
            spread = math.hypot(spread, forgotten)
        published = limit.scaled(scale, spread).below(ADHESION_CEILING)
        return TrustedLimit(published, trusted.mismatch)


def _on_base_curve(m: AdhesionMeasurement, friction_scale: float) -> AdhesionMeasurement:
    """``m`` with its adhesion [-] and variance divided by the effects' friction scale."""
    if friction_scale == 1.0:
        return m
    return replace(
        m, adhesion=m.adhesion / friction_scale, adhesion_var=m.adhesion_var / friction_scale**2
    )
