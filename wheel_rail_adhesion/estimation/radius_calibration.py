"""Online calibration of the rolling radius from free rolling (wheel-diameter compensation).

A wheel whose true rolling radius differs from the rig sheet's, R_true = R (1 + e), biases
the measured creepage and adhesion: with s = 1 - omega R_true / V the creepage the contact
sees and s_m = 1 - omega R / V the one computed with the declared radius,

    s = s_m (1 + e) - e,        mu = mu_m / (1 + e)

(the balance mu = (T_b + J domega/dt) / (n Q R) divides by the radius; the simulator's
:class:`~wheel_rail_adhesion.sim.true_effects.RigCreepageOffset` is the same relation).
At |s_opt| ~ 0.01 a radius error of 1.6 mm on 460 mm (e = -0.35 %) moves the creepage
by a third of s_opt, enough to bend the fitted curve and to set off false changes of
surface.

Wheel-slide protection compensates the wheel diameter the same way (EN 15595:2018, the
diameter compensation of the WSP's speed sensing): while the wheelset rolls freely the true
creepage is ~0, so the measured one is the offset. Free rolling here is what the wheelset
balance shows: |mu_m| at most ``FREE_ROLLING_ADHESION`` (no brake torque and no wheel
acceleration worth the name, i.e. a steady speed); on Polach's initial slope (k_A C pi a^2 b
/ (Q f), ~40-130 per unit creepage on the wet and dry sets) that leaves a true creepage of
at most ~1e-4, small against the offsets this corrects (2e-3 per mm).

The offset estimate is the precision-weighted mean of the free-rolling creepages
e/(1 + e) = s_m, over a memory of ``MEMORY_TIME`` of free rolling so that a slowly changing
radius (wear, temperature) is followed; it is bounded to +-``bound`` of the radius and
forgotten on a time jump (:meth:`RadiusCalibration.reset`).
"""

from __future__ import annotations

import math
from dataclasses import replace

from wheel_rail_adhesion.estimation.measurement import AdhesionMeasurement

FREE_ROLLING_ADHESION = 0.005
"""|mu| from the wheelset balance at or below which the wheelset rolls freely [-]: about
4 sigma of the balance's noise at the bundled rig's sensors (sigma_mu ~ 1.3e-3) and a
true creepage below ~1e-4 on Polach's initial slope (module docstring)."""
MEMORY_TIME = 10.0
"""Free-rolling time over which the offset is averaged [s]: older free rolling fades, so a
changing radius is followed within ~10 s of free rolling."""
MIN_FREE_ROLLING = 0.2
"""Free-rolling time before the offset is applied [s] (10 measurements at 50 Hz)."""


class RadiusCalibration:
    """Rolling-radius error e [-] learnt while the wheelset rolls freely (module docstring).

    ``bound``: largest |e| [-] the calibration may apply (0.03 = +-3 % of the radius).
    ``enabled``: False leaves every measurement as it is and the offset at 0.
    """

    def __init__(self, *, bound: float = 0.03, enabled: bool = True) -> None:
        if not 0.0 <= bound < 0.5:
            raise ValueError("radius calibration bound must lie in [0, 0.5)")
        self.bound = bound
        self.enabled = enabled
        self.reset()

    def reset(self) -> None:
        """Forget what was learnt (after a time jump: perhaps another wheelset)."""
        self._weight = 0.0  # sum of precisions 1/var(s_m) of the free-rolling creepages
        self._sum = 0.0  # precision-weighted sum of the free-rolling creepages
        self._free_time = 0.0  # free-rolling time seen [s]
        self._last_stamp: float | None = None

    @property
    def radius_error(self) -> float:
        """e = R_true/R - 1 [-] applied to the measurements (0 until learnt or disabled)."""
        if not self.enabled or self._free_time < MIN_FREE_ROLLING or self._weight <= 0.0:
            return 0.0
        offset = self._sum / self._weight  # s_m in free rolling = e / (1 + e)
        e = offset / (1.0 - offset)
        return min(max(e, -self.bound), self.bound)

    @property
    def creepage_offset(self) -> float:
        """Creepage of the free-rolling wheel on the declared radius, e/(1 + e) [-]: what is
        taken off the measured creepage near s = 0 (published in the estimate)."""
        e = self.radius_error
        return e / (1.0 + e)

    def correct(self, m: AdhesionMeasurement) -> AdhesionMeasurement:
        """Learn from ``m`` when it is free rolling, then return it with the creepage and
        adhesion of the calibrated radius (s = s_m (1 + e) - e, mu = mu_m / (1 + e); the
        variances scaled alike)."""
        dt = 0.0 if self._last_stamp is None else min(max(m.stamp - self._last_stamp, 0.0), 1.0)
        self._last_stamp = m.stamp
        if not self.enabled:
            return m
        if abs(m.adhesion) <= FREE_ROLLING_ADHESION and m.creepage_var > 0.0:
            fade = math.exp(-dt / MEMORY_TIME)
            precision = 1.0 / m.creepage_var
            self._weight = fade * self._weight + precision
            self._sum = fade * self._sum + precision * m.creepage
            self._free_time += dt
        e = self.radius_error
        if e == 0.0:
            return m
        scale = 1.0 + e
        return replace(
            m,
            creepage=m.creepage * scale - e,
            creepage_var=m.creepage_var * scale * scale,
            adhesion=m.adhesion / scale,
            adhesion_var=m.adhesion_var / (scale * scale),
        )
