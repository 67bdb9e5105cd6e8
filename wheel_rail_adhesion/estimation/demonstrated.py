"""The adhesion the rails have demonstrated: what the measurements alone prove of the peak.

The rails have transmitted |mu| - 2 sigma_mu since the last change of surface, so the peak
is at least that (:class:`DemonstratedAdhesion`, a lower bound one glitch cannot raise).
Once the creepage has gone on past the bound's creepage and the adhesion fell short of
it, the data bracket the peak; the falling branch then tells whether the surface has risen
since (cleaned by the sliding) or declined (heated), and the bracket ages with the time
and the heating of the contact since the rails last showed the surface, and with the
change of the vehicle speed since (the friction depends on the sliding speed). How the
published limit uses all this is :mod:`~wheel_rail_adhesion.estimation.trust`'s.
"""

from __future__ import annotations

import math
from collections import deque

from wheel_rail_adhesion.estimation.falling_branch import FallingBranch
from wheel_rail_adhesion.estimation.law_filter import CHANGE_MIN_CREEPAGE
from wheel_rail_adhesion.estimation.measurement import AdhesionMeasurement
from wheel_rail_adhesion.physics.effects import frictional_power

DEMONSTRATION_SIGMAS = 2.0
"""Measurement sigmas taken off |mu| before it counts as demonstrated [-] (~98 % one-sided)."""
DEMONSTRATION_RUN = 3
"""Measurements in a row the demonstrated adhesion is the smallest of [-]: one glitch of
the torque channel does not raise the bound."""
SPEED_SENSITIVITY = 0.2
"""Relative std the bound gains per unit of |ln(V / V_shown)|, the log of the vehicle speed
over the one at which the rails last showed it [-]: the friction depends on the sliding
speed (and wet friction on the speed itself), so the peak moves with the speed; on
Polach's (2005) dry and wet sets on the rig's contact d ln(mu_max)/d ln(V) is -0.13 at
80 km/h to -0.20 at 300 km/h, and 0.2 is the largest of these
(:meth:`DemonstratedAdhesion.speed_spread`)."""
SPEED_BAND = 0.5
"""Relative change of the vehicle speed, from the one the bound was first shown at, after
which the demonstrated adhesion restarts [-]: at half or 1.5 times the speed the bound's
speed spread (:data:`SPEED_SENSITIVITY`) has reached 8-14 %. Chosen on the matrix's tune
part: with a restart at 5 % (every ~0.4 s of hard braking at 80 km/h) the braking sweeps
lost their bracket and the model's sigma spoke alone (the thermal sweep with speed
dependence T40 83 % coverage, the torque-late sweep with speed dependence T46 68 %); with
0.5 both reach 100 % (T43, cleaning with speed dependence, 46 -> 58 %; 0.25: 20 %),
and 1.0 changes nothing more."""
REVISIT_BAND = 1.25
"""Creepages within this factor of the one where the bound was shown revisit it [-]."""
REVISIT_SHORTFALL = 0.03
"""Relative shortfall below the bound that, at a revisited creepage, means the rails no
longer transmit it [-]: Polach's dry and wet curves stay within ~2.5 % of their peak over
s_opt/1.25 ... 1.25 s_opt on the bundled rig, and a curve still rising at the bound's
creepage transmits more beyond it. So it counts over the whole revisit band where the bound
lies at the peak (bracketed) or beyond it (risen past a bracketed peak: a cleaned surface
taking the water back as the wheel comes down falls short below it), and otherwise only
from the bound's creepage up: below a bound on the rising branch the curve falls short by
its slope (a slip controller backing off from 0.0035 to 0.0027 on a wet surface whose peak
lies at 0.0125: 20 % short), which counted so cost the dry-to-wet slip control held low
T57 its bound every 0.1-0.5 s and left the model re-opened on the lowest readings (a limit
of 0.09 published at a truth of 0.26, against the 0.17 the rails had shown)."""
HEAT_TIME_CONSTANT = 2.0
"""Time constant of the contact's heat state [s]: a first-order lag of the frictional
power per contact, the lumped running-band temperature rise, which follows the power a
sliding wheel puts in and falls once it rolls (the band heats and cools over the seconds
a wheel slides: Ertz & Knothe 2002). Chosen on the matrix's tune part with the spread per
watt (:data:`~.trust.HEAT_SPREAD`): with 0.5, 1 and 2 s the smallest spread that keeps
every thermal run there from over-claiming is 7e-7 per W (with 4 s, T38 over-claims at
7e-7), and 2 s costs the fewest sharpness failures there (14 against 15)."""
RECOVERY_MIN = 0.10
"""Relative rise of the falling branch, at a creepage no smaller, that says the surface
improved while the peak was bracketed [-]. Chosen on the matrix's tune part: with 3 % (the
revisit shortfall) the noise of a clean sweep at 3x sensor noise and a torque 40 ms late
(T07, T33) read as a rise and lifted the limit by 3-3.5 %; with 10 % no clean run moves,
and the cleaning sweeps' coverage rises (T26 32 -> 74 %; accept part: A26, A37 likewise)."""


def sure_creepage(m: AdhesionMeasurement) -> float:
    """|s| - 2 sigma_s [-]: the creepage the measurement surely reached, not where the
    creepage's noise scattered it."""
    return abs(m.creepage) - DEMONSTRATION_SIGMAS * math.sqrt(max(m.creepage_var, 0.0))


class DemonstratedAdhesion:
    """The largest adhesion the rails have surely transmitted since :meth:`reset` [-]: the
    maximum over measurements of the smallest |mu| - 2 sigma_mu of the last
    :data:`DEMONSTRATION_RUN` (a lower bound of the peak; module docstring).

    ``normal_load``: Q per contact [N], with which the frictional power heats the contact
    (:attr:`heat`).
    """

    def __init__(self, normal_load: float) -> None:
        self.normal_load = normal_load  # Q per contact [N], for the frictional power
        self.heat = 0.0  # the contact's heat state: lagged frictional power [W]
        self.speed = math.nan  # the newest measurement's |V| [m/s]
        self.reset()

    def reset(self) -> None:
        """Forget (a change of surface, a time jump)."""
        self.value = 0.0
        self.sigma = 0.0
        self._creepage = math.nan  # |s| where the bound was shown [-]
        self._reset_speed = math.nan  # the vehicle speed at the last reset (SPEED_BAND) [m/s]
        self._short_run = 0  # revisits in a row that fell short of the bound
        self.bracketed = False  # the adhesion fell short of the bound beyond its creepage
        self._risen_beyond = False  # the bound was raised beyond a bracketed peak's creepage
        self._risen_from_creepage = math.nan  # that bracketed peak's |s| [-]
        self.shown_at = math.nan  # when the rails last showed the bound [s]
        self.shown_speed = math.nan  # at which vehicle speed |V| [m/s]
        self.shown_heat = math.nan  # the heat state by then [W]
        self.stamp = math.nan  # the newest measurement's [s]
        self.drift_rate = 0.0  # relative rate the surface has been seen to move at [1/s]
        self._rise_from: tuple[float, float] | None = None  # (peak, when shown) risen from
        self._lowest_creepage = math.inf  # smallest |s| since the reset [-]
        self.restart_tracking()
        self._recent: deque[tuple[float, float]] = deque(maxlen=DEMONSTRATION_RUN)

    @property
    def peak_unlocated(self) -> bool:
        """The falling branch rose above a bracketed peak (the surface improved while the
        wheel slid, e.g. cleaned), and the creepage has not come down past the new peak
        since (below the new bound's creepage and the old peak's, with the rails surely
        short of the bound: a falling branch that is flat at large sliding speeds stays
        as high, and a cleaned surface that takes the water back as the wheel comes down
        falls short on its falling branch too): the new peak lies at a creepage below
        every one seen on the new surface, higher than the bound by an amount the data do
        not tell."""
        return self._risen_beyond

    @property
    def falling_from(self) -> float:
        """|s| beyond which the bound's falling branch lies [-]: the bound's creepage out
        of its revisit band (NaN before any bound)."""
        return self._creepage * REVISIT_BAND

    @property
    def creepage(self) -> float:
        """|s| where the bound was shown [-] (NaN before any bound)."""
        return self._creepage

    def beyond_bound(self, s: float) -> bool:
        """Whether creepage ``s`` [-] lies on the bound's falling branch."""
        return s > self.falling_from

    def restart_tracking(self) -> None:
        """Forget the falling branch's rise and decline seen so far (a reset, a new bound,
        a flagged change that may have moved the whole branch)."""
        self.recovery = 1.0  # factor the surface has risen by while bracketed [-]
        self.decline = 1.0  # factor the surface has fallen by while bracketed [-]
        self._floor = math.inf  # lowest |mu| + 2 sigma beyond the bound's creepage [-]
        self._floor_creepage = math.inf  # at which |s| [-]
        self._falling = FallingBranch()

    def rise(self, factor: float, s: float) -> None:
        """The surface rose by ``factor`` [-], as the falling branch across a flagged
        change showed at creepage ``s`` [-]
        (:mod:`~wheel_rail_adhesion.estimation.flagged_change`): a bracketed peak rises by
        as much; the new surface has been seen from ``s`` on only, so a bound it shows
        beyond the old peak is bracketed only once the creepage came up to it from below."""
        self._lowest_creepage = s
        if self.bracketed:
            self.recovery = max(self.recovery, factor)

    def _track_falling_branch(self, s: float, stamp: float) -> None:
        """While bracketed: whether the falling branch is as high as it was
        (:mod:`~wheel_rail_adhesion.estimation.falling_branch`). When the last
        :data:`DEMONSTRATION_RUN` measurements' |mu| + 2 sigma all fall short of the
        reference, the surface has declined since the reference by at least their ratio
        (frictional heating: Polach's curve scales with the friction f far from the origin,
        at the peak and beyond alike, as in :meth:`_track_recovery`); when they reach it,
        it is as it was then. Either way the surface is known as well as it was at the
        reference: the decline composes with the reference's, and the bracket's age is
        the reference's. When their |mu| - 2 sigma all lie above the lowest |mu| + 2 sigma
        the branch showed at a creepage no larger, the surface has risen by that ratio
        (:attr:`recovery`): on the way back down a stationary branch is higher at the
        smaller creepage, never above what it showed there, so a revisit shows a cleaning
        that the branch's lowest point alone (:meth:`_track_recovery`) cannot."""
        ref = self._falling.reference(s, stamp)
        if ref is not None and len(self._recent) == DEMONSTRATION_RUN:
            upper = max(lo + 2.0 * DEMONSTRATION_SIGMAS * sd for lo, sd in self._recent)
            self.decline = ref.decline * min(upper / ref.lower, 1.0)
            self.shown_at = max(self.shown_at, stamp - ref.age)
            self.shown_heat = max(self.shown_heat, self.heat - ref.heat_rise)
        if len(self._recent) == DEMONSTRATION_RUN:  # a revisit surely above the branch
            risen = min(self._recent)[0] / self._falling.ceiling(s, stamp)
            if risen > 1.0 + RECOVERY_MIN:
                self.recovery = max(self.recovery, risen)
        lower, sigma = self._recent[-1]
        self._falling.record(
            s,
            stamp,
            lower,
            self.decline,
            self.age_at(stamp),
            self.heat_rise(),
            lower + 2.0 * DEMONSTRATION_SIGMAS * sigma,
        )

    def age_at(self, stamp: float) -> float:
        """Time from when the rails last showed the surface as the bracket holds it to
        ``stamp`` [s]."""
        return max(stamp - self.shown_at, 0.0)

    def drift(self) -> float:
        """Relative move [-] the surface may have made since the rails last showed it, at
        the rate it has been seen to move (:attr:`drift_rate`)."""
        return self.drift_rate * self.age_at(self.stamp)

    def heat_rise(self) -> float:
        """How much the heat state has risen since the rails showed the surface [W]; 0 if
        it has fallen (a cooler contact than then) and before any bound."""
        rise = self.heat - self.shown_heat
        return rise if rise > 0.0 else 0.0  # also before any bound (NaN)

    def _add_heat(self, m: AdhesionMeasurement) -> None:
        """The heat state after the measurement: the frictional power per contact
        (:func:`~wheel_rail_adhesion.physics.effects.frictional_power`) through a
        first-order lag of :data:`HEAT_TIME_CONSTANT` (exact for a power held over the step;
        dt <= 1 s)."""
        dt = m.stamp - self.stamp
        if dt > 0.0:
            power = frictional_power(m.adhesion, self.normal_load, m.creepage, m.vehicle_speed)
            weight = 1.0 - math.exp(-min(dt, 1.0) / HEAT_TIME_CONSTANT)
            self.heat += (float(power) - self.heat) * weight

    def _note_drift(self, rise_from: tuple[float, float], shown: float, stamp: float) -> None:
        """A bound ``shown`` [-] at ``stamp`` [s] above the peak bracketed before it
        (``rise_from``: that peak [-] and when the rails last showed it [s]): the surface
        has risen since, at a relative rate that the ageing of what they show from now on
        carries (:attr:`drift_rate`): a surface the sliding cleans may return as fast once
        it rests (re-contamination: Voltr & Lata 2015)."""
        peak, shown_at = rise_from
        elapsed = stamp - shown_at
        if elapsed > 0.0 and shown > (1.0 + RECOVERY_MIN) * peak:  # not a bracket's noise
            self.drift_rate = max(self.drift_rate, math.log(shown / peak) / elapsed)

    def _mark_shown(self, stamp: float) -> None:
        """The rails showed the surface at ``stamp`` [s]: both ages restart."""
        self.shown_at, self.shown_heat = stamp, self.heat
        self.shown_speed = self.speed

    def speed_spread(self) -> float:
        """Relative move [-] the peak may have made with the vehicle speed since the rails
        last showed the bound (:data:`SPEED_SENSITIVITY`); 0 before any bound."""
        if not self.shown_speed > 0.0 or not self.speed > 0.0:
            return 0.0
        return SPEED_SENSITIVITY * abs(math.log(self.speed / self.shown_speed))

    def _track_recovery(self, s: float, mu: float, sigma: float) -> None:
        """While bracketed: the falling branch's lowest point, and by how much the rails
        later transmit more at a creepage no smaller (a stationary curve falls there:
        the surface improved, e.g. cleaned by the sliding). The peak is taken to have
        risen by as much: Polach's mu = (2 f/pi)(k_A eps/(1 + (k_A eps)^2) + arctan(k_S eps))
        (Polach 2005; the review, eqs. 14-15) scales with the friction f where eps is large,
        at the peak and beyond it alike."""
        if mu + DEMONSTRATION_SIGMAS * sigma < self._floor:
            self._floor, self._floor_creepage = mu + DEMONSTRATION_SIGMAS * sigma, s
        elif s >= self._floor_creepage and len(self._recent) == DEMONSTRATION_RUN:
            risen = min(self._recent)[0] / self._floor
            if risen > 1.0 + RECOVERY_MIN:
                self.recovery = max(self.recovery, risen)

    def add(self, m: AdhesionMeasurement) -> None:
        """Take one measurement."""
        if not abs(m.vehicle_speed - self._reset_speed) <= SPEED_BAND * abs(self._reset_speed):
            self.reset()  # another speed (or the first measurement): another limit
            self._reset_speed = m.vehicle_speed
        self.speed = abs(m.vehicle_speed)
        sigma = math.sqrt(max(m.adhesion_var, 0.0))
        s = abs(m.creepage)
        self._add_heat(m)
        self._lowest_creepage = min(self._lowest_creepage, s)
        surely_short = abs(m.adhesion) + 2.0 * DEMONSTRATION_SIGMAS * sigma < self.value
        below = min(self._creepage, self._risen_from_creepage)  # min(x, nan) is x
        if s * REVISIT_BAND < below and surely_short:
            self._risen_beyond = False  # down past the new peak: the rails fell short of it
        if self._creepage / REVISIT_BAND <= s <= self._creepage * REVISIT_BAND:
            short = abs(m.adhesion) + DEMONSTRATION_SIGMAS * sigma
            # below a bound on a curve still rising there it transmits less by its slope: a
            # shortfall counts there only where the bound lies at the peak (bracketed) or
            # beyond it (risen past a bracketed peak), else from the bound's creepage on
            at_or_past_peak = self.bracketed or self._risen_beyond
            counts = at_or_past_peak or s >= self._creepage
            short_of_bound = counts and short < (1.0 - REVISIT_SHORTFALL) * self.value
            self._short_run = self._short_run + 1 if short_of_bound else 0
            risen = (
                abs(m.adhesion) - DEMONSTRATION_SIGMAS * sigma > (1.0 + RECOVERY_MIN) * self.value
            )  # not as it was: a surface risen since (a new bound follows)
            if not short_of_bound and not risen:
                self._mark_shown(m.stamp)  # shown again
            if self._short_run >= DEMONSTRATION_RUN:  # the rails no longer transmit it
                speed = self._reset_speed
                self.reset()
                self._reset_speed = speed
        elif (
            sure_creepage(m) > self.falling_from  # not the creepage's noise
            and self._creepage >= CHANGE_MIN_CREEPAGE  # below it no curve has its peak
            and self._lowest_creepage * REVISIT_BAND <= self._creepage  # came up to it
            and abs(m.adhesion) < self.value
        ):
            self.bracketed = True
            self._rise_from = None
        self._recent.append((abs(m.adhesion) - DEMONSTRATION_SIGMAS * sigma, sigma))
        if self.bracketed and self.beyond_bound(s):
            self._track_recovery(s, abs(m.adhesion), sigma)
            self._track_falling_branch(s, m.stamp)
        if len(self._recent) == DEMONSTRATION_RUN:
            shown, shown_sigma = min(self._recent)
            if shown > self.value:
                if self.bracketed:
                    self._rise_from = (self.value, self.shown_at)
                if self._rise_from is not None:
                    self._note_drift(self._rise_from, shown, m.stamp)
                beyond = self.bracketed and self.beyond_bound(s)
                if beyond and not self._risen_beyond:
                    self._risen_from_creepage = self._creepage
                self._risen_beyond = self._risen_beyond or beyond
                self.value, self.sigma, self._creepage = shown, shown_sigma, s
                self.bracketed = False
                self._mark_shown(m.stamp)
                self.restart_tracking()
        self.stamp = m.stamp
