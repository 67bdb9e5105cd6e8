"""RigEffects the falling-friction models lack, as switchable parts of the rig simulator.

A falling-friction creep-force model (Polach's model with a law f(w) of the sliding speed
w = s*V) describes a steady state of a surface that does not change. Measured roller-rig
curves show more (the references below):

- ``thermal``: frictional heat raises the contact temperature, and friction falls with
  temperature (Ertz & Knothe 2002; CONTACT's temperature-dependent friction, Vollebregt).
- ``cleaning``: the energy dissipated in the contact removes a contaminant (water,
  third-body) layer, which re-forms from the supply; friction moves between the
  contaminated and the clean characteristic with the layer (Voltr & Lata 2015;
  Allotta, Meli, Ridolfi & Rindi 2014). This makes adhesion recover after the valley.
- ``creepage_offset``: the true rolling radius differs from the declared one, which biases
  the creepage computed from the rig sheet (EN 15595 treats wheel-diameter differences).
- ``sensor_delay``: one channel is stamped later than the physical time it describes.
- ``speed_dependence``: wet adhesion falls with the vehicle speed through the water film
  (the trend Zhang's speed-dependent law was fitted to).

Each effect is a frozen value object: ``enabled`` and a few physical parameters with SI
units, defaults of physically plausible size (orders of magnitude from the sources named;
none of the defaults is fitted to a published data set). The lumped state equations are
this module's formulation of the mechanisms the sources describe, not their equations.

Sources:
    Allotta B., Meli E., Ridolfi A., Rindi A. (2014): Development of an innovative
    wheel-rail contact model for the analysis of degraded adhesion in railway systems.
    Tribology International 69, 128-140.
    EN 15595: Railway applications - Braking - Wheel slide protection.
    Ertz M., Knothe K. (2002): A comparison of analytical and numerical methods for the
    calculation of temperatures in wheel/rail contact. Wear 253, 498-508.
    Hamrock B. J., Dowson D. (1977): Isothermal elastohydrodynamic lubrication of point
    contacts, part III - fully flooded results. J. Lubrication Technology 99, 264-276.
    Voltr P., Lata M. (2015): Transient wheel-rail adhesion characteristics under the
    cleaning effect of sliding. Vehicle System Dynamics 53(5), 605-618.
    Vollebregt E.: CONTACT user guide, temperature-dependent friction (the piecewise-linear
    form used here is this module's reading of it and was not checked against the guide).
    Zhang W., Chen J., Wu X., Jin X. (2002): Wheel/rail adhesion and analysis by using full
    scale roller rig. Wear 253, 82-88.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from wheel_rail_adhesion.estimation.samples import CHANNELS, WHEEL_SPEED

Array = NDArray[np.float64]


@dataclass(frozen=True)
class RigThermal:
    """Lumped contact (running-band surface) temperature rise T [K] and its friction loss.

    Heating by the frictional power of one contact P = mu*Q*w [W] (w = s*V the sliding
    speed) through a first-order thermal element:

        dT/dt = (r_th * P - T) / tau_T                       (lumped first-order balance)

    r_th = ``thermal_resistance`` [K/W] is the steady rise per watt, tau_T =
    ``time_constant`` [s] the heating/cooling time of the band. Ertz & Knothe (2002) compute
    contact temperatures of several hundred kelvin at large creepage; the defaults give
    ~350 K at 140 kW (creepage 0.3 at 120 km/h, dry). The friction coefficient is scaled by

        theta(T) = 1 - (1 - r_hot) * clip((T - T_1)/(T_2 - T_1), 0, 1)

    piecewise linear between ``onset_temperature`` T_1 and ``full_temperature`` T_2 [K]
    (friction interpolated linearly between two temperatures, after CONTACT's
    temperature-dependent friction - form not checked against the CONTACT guide), with
    ``hot_friction_ratio`` r_hot = f(T >= T_2)/f(cold) [-].
    """

    enabled: bool = False
    thermal_resistance: float = 2.5e-3
    time_constant: float = 2.0
    onset_temperature: float = 100.0
    full_temperature: float = 600.0
    hot_friction_ratio: float = 0.6

    def __post_init__(self) -> None:
        _positive(self, "thermal_resistance", "time_constant")
        if not 0.0 <= self.onset_temperature < self.full_temperature:
            raise ValueError("thermal: need 0 <= onset_temperature < full_temperature [K]")
        if not 0.0 < self.hot_friction_ratio <= 1.0:
            raise ValueError("thermal: hot_friction_ratio must lie in (0, 1]")

    def temperature_rate(self, temperature: float, power: float) -> float:
        """dT/dt [K/s] at temperature rise T [K] and frictional power P [W] per contact."""
        if not self.enabled:
            return 0.0
        return (self.thermal_resistance * power - temperature) / self.time_constant

    def friction_factor(self, temperature: ArrayLike) -> Array | float:
        """theta(T) [-]: friction at temperature rise T [K] relative to the cold surface."""
        if not self.enabled:
            return 1.0
        x = (np.asarray(temperature, dtype=float) - self.onset_temperature) / (
            self.full_temperature - self.onset_temperature
        )
        return 1.0 - (1.0 - self.hot_friction_ratio) * np.clip(x, 0.0, 1.0)


@dataclass(frozen=True)
class RigCleaning:
    """Contaminant layer h [-] (1 full layer, 0 clean) removed by dissipated energy.

    Each pass of the contact over the roller's running band dissipates e = P/(2b*V)
    [J/m^2] per unit band area (P = mu*Q*w [W] the frictional power of one contact, 2b the
    contact width [m], V the rolling speed [m/s]). Energy beyond a threshold e_0 removes
    layer; the supply h_s (water on: 1, dry: 0) re-contaminates the band with a time
    constant:

        dh/dt = - h * max(P - e_0*2b*V, 0) / (e_c * A_band) + (h_s - h) / tau_r
                                                                (lumped layer balance)

    A_band = 2b * 2*pi*R_roller [m^2] is the band the contact sweeps each revolution,
    e_c = ``removal_energy`` [J/m^2] the dissipated energy per unit band area, beyond the
    threshold, that removes the fraction 1 - 1/e of the layer, e_0 = ``threshold_energy``
    [J/m^2] the energy per pass the band takes without losing layer (heat conducted away
    before the film is squeezed out or evaporated; 0 makes removal proportional to the
    power), tau_r = ``recontamination_time`` [s].

    Friction moves between the contaminated and the clean characteristic with h (see
    :class:`~wheel_rail_adhesion.sim.true_contact.RigContact`). Voltr & Lata (2015) evaluate
    measured curves as such transitions between a contaminated and a cleaned
    characteristic, driven by the energy dissipated in the contact and marked at low
    adhesion; Allotta et al. (2014) model the adhesion recovery from large sliding and the
    specific energy dissipated. With the defaults removal sets in at ~40 kW per contact at
    120 km/h on a 0.5 m roller (wet rail, creepage ~0.1, past the adhesion peak), and the
    steady layer h = 1/(1 + tau_r*(P - P_0)/(e_c*A_band)), P_0 = e_0*2b*V, is ~0.17 at
    0.3 creepage (~125 kW).
    Without the effect the layer equals the supply at all times.
    """

    enabled: bool = False
    removal_energy: float = 1.0e6
    threshold_energy: float = 1.1e5
    recontamination_time: float = 2.0

    def __post_init__(self) -> None:
        _positive(self, "removal_energy", "recontamination_time")
        if not self.threshold_energy >= 0.0:
            raise ValueError("cleaning: threshold_energy must be >= 0 [J/m^2]")

    def layer_rate(
        self,
        layer: float,
        supply: float,
        power: float,
        *,
        swept_area_rate: float,
        band_area: float,
    ) -> float:
        """dh/dt [1/s] for layer h and supply h_s [-], frictional power P [W], the band area
        the contact sweeps per second 2b*V [m^2/s] and the band area A_band [m^2]."""
        excess = max(power - self.threshold_energy * swept_area_rate, 0.0)
        removal = layer * excess / (self.removal_energy * band_area)
        return -removal + (supply - layer) / self.recontamination_time


@dataclass(frozen=True)
class RigCreepageOffset:
    """True rolling radius R_true = R_declared * (1 + ``radius_error``) [-].

    Creepage computed with the declared radius is then s_m = (s + e)/(1 + e) for the true
    creepage s and radius error e, i.e. biased by about e (+0.5 % radius: +0.005 creepage,
    comparable with the optimal creepage itself), and the adhesion from the wheelset
    balance is scaled by R_true/R_declared. EN 15595 (wheel slide protection) treats such
    wheel-diameter differences explicitly.
    """

    enabled: bool = False
    radius_error: float = 0.005

    def __post_init__(self) -> None:
        if not -0.05 < self.radius_error < 0.05:
            raise ValueError("creepage_offset: radius_error must lie within +-5 %")

    def true_radius(self, declared_radius: float) -> float:
        """R_true [m] from the declared rolling radius [m]."""
        return declared_radius * (1.0 + self.radius_error) if self.enabled else declared_radius


@dataclass(frozen=True)
class RigSensorDelay:
    """``channel`` (one of samples.CHANNELS) stamped ``delay`` [s] after the time it shows.

    A message stamped t carries the value at t - delay (e.g. a filter or bus delay in the
    logging path ahead of the time-stamping). The brake controller reads the sensor
    directly and does not see the delay.
    """

    enabled: bool = False
    channel: str = WHEEL_SPEED
    delay: float = 0.015

    def __post_init__(self) -> None:
        if self.channel not in CHANNELS:
            raise ValueError(
                f"sensor_delay: channel must be one of {CHANNELS}, got {self.channel!r}"
            )
        if not 0.0 <= self.delay < 1.0:
            raise ValueError("sensor_delay: delay must lie in [0, 1) s")

    def delay_of(self, channel: str) -> float:
        """Stamping delay [s] of ``channel``."""
        return self.delay if self.enabled and channel == self.channel else 0.0


@dataclass(frozen=True)
class RigSpeedDependence:
    """Friction of the contaminated (wet) surface falling with the vehicle speed V [m/s].

        phi(V) = (1 + (V_ref/V_w)^n) / (1 + (V/V_w)^n)

    scales the friction of the contaminated characteristic (phi(V_ref) = 1, so the wet
    law's parameters hold at ``reference_speed`` V_ref). The form is a load share: the
    water film carries a growing part of the load as it thickens, and the EHL film
    thickness grows with the rolling speed as V^0.67 (Hamrock & Dowson 1977), hence
    n = ``exponent`` = 0.67 and a speed scale V_w = ``film_speed`` [m/s]. Wet adhesion
    falling with speed is what Zhang et al. (2002, full-scale roller rig) measured and
    Zhang's speed-dependent law describes; the defaults lower wet friction by ~40 % from
    100 to 300 km/h (size of that order, not fitted to their data).
    """

    enabled: bool = False
    reference_speed: float = 27.78
    film_speed: float = 13.0
    exponent: float = 0.67

    def __post_init__(self) -> None:
        _positive(self, "reference_speed", "film_speed", "exponent")

    def friction_factor(self, vehicle_speed: ArrayLike) -> Array | float:
        """phi(V) [-] at vehicle speed V [m/s]."""
        if not self.enabled:
            return 1.0
        v = np.abs(np.asarray(vehicle_speed, dtype=float))
        ref = 1.0 + (self.reference_speed / self.film_speed) ** self.exponent
        return ref / (1.0 + (v / self.film_speed) ** self.exponent)


@dataclass(frozen=True)
class RigEffects:
    """All effects of one simulated test; each is off unless ``enabled``."""

    thermal: RigThermal = field(default_factory=RigThermal)
    cleaning: RigCleaning = field(default_factory=RigCleaning)
    creepage_offset: RigCreepageOffset = field(default_factory=RigCreepageOffset)
    sensor_delay: RigSensorDelay = field(default_factory=RigSensorDelay)
    speed_dependence: RigSpeedDependence = field(default_factory=RigSpeedDependence)

    @property
    def enabled(self) -> tuple[str, ...]:
        """Names of the enabled effects."""
        return tuple(name for name in EFFECT_NAMES if getattr(self, name).enabled)


EFFECT_NAMES = ("thermal", "cleaning", "creepage_offset", "sensor_delay", "speed_dependence")
"""Names of the effects, as attributes of :class:`RigEffects`."""


def _positive(obj: object, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (np.isfinite(value) and value > 0.0):
            raise ValueError(
                f"{type(obj).__name__.lower()}: {name} must be positive, got {value!r}"
            )
