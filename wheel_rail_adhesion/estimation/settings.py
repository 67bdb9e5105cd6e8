"""The estimator's settings: :class:`EstimatorConfig`, read from and written to the flat
params-file keys of ``config/adhesion_estimator.yaml`` (the key table is
:mod:`wheel_rail_adhesion.config.keys`), and the names of its special values.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

from wheel_rail_adhesion.errors import ConfigurationError
from wheel_rail_adhesion.estimation.law_filter import FilterSettings
from wheel_rail_adhesion.estimation.measurement import SensorNoise
from wheel_rail_adhesion.estimation.plausibility import PlausibilityLimits
from wheel_rail_adhesion.estimation.samples import BRAKE_TORQUE, VEHICLE_SPEED, WHEEL_SPEED
from wheel_rail_adhesion.physics.contact import KALKER_POISSON_RATIO, STEEL_SHEAR_MODULUS
from wheel_rail_adhesion.physics.effects import EFFECTS
from wheel_rail_adhesion.physics.friction_laws import FRICTION_LAWS

PRIOR_PREFIX = "prior."
"""Params keys ``prior.<parameter>`` centre the law's prior (written by analyze)."""
NO_EFFECT = "none"
"""``effect`` value of the plain model."""
CHANNEL_DELAY_KEYS: Mapping[str, str] = {
    WHEEL_SPEED: "wheel_speed_delay",
    VEHICLE_SPEED: "vehicle_speed_delay",
    BRAKE_TORQUE: "brake_torque_delay",
}
"""Key of each channel's stamping delay [s]: positive when the channel's stamps lag the
true time (a message stamped t shows the value at t - delay). Only the lags between the
channels are identifiable from the measurements (shifting all three alike shifts the
estimates in time and nothing else); analyze pins the vehicle speed's at 0."""
NO_AXLES = "none"
"""``other_axles`` value of a node that owns every axle on its input topics (a ROS string
array parameter cannot be empty)."""
AUTO = "auto"
"""``friction_law`` value that runs the bank of :data:`AUTO_CANDIDATES`."""
AUTO_CANDIDATES = ("polach_exponential", "rational")
"""Laws of the automatic selection: the two families the review found to fit roller-rig
data best (exponential, rational)."""


_NESTED = frozenset({"noise", "filter", "effect_parameters", "law_prior", "plausibility"})


def _effect_keys(effect: str) -> set[str]:
    """Params keys of one effect (the node declares every effect's keys; only the active
    effect's belong to the configuration)."""
    return set(EFFECTS[effect].keys)


@dataclass(frozen=True)
class EstimatorConfig:
    """Estimator settings (the non-rig keys of ``config/adhesion_estimator.yaml``).

    friction_law: registry name of the law, or "auto" for the bank.
    publish_rate [Hz], derivative_window [s], min_vehicle_speed [m/s],
    stale_timeout [s], alignment_delay [s]: see the config file.
    slip_area_ratio: k_S/k_A [-], or None to estimate k_S separately.
    shear_modulus [Pa], poisson_ratio [-]: the contact's elastic constants.
    radius_calibration: learn the rolling-radius error while rolling freely, within
    +-radius_calibration_bound [-] of the radius (:mod:`.radius_calibration`; off when the
    model carries the creepage_offset effect, which fixes it instead).
    effect, effects: the effects added to the model, in the order analyze added them
    (``effect`` alone is the older single-effect form; both are merged, ``effect`` ends
    up the first of ``effects``); effect_parameters: the parameters of all of them.
    wheel_speed_delay, vehicle_speed_delay, brake_torque_delay [s]: see
    :data:`CHANNEL_DELAY_KEYS`.
    other_axles: wheelset names on the input topics that other estimators own (one
    estimator per group of axles, e.g. per bogie, each on a core of its own): their
    readings are skipped, not refused as unknown.
    """

    friction_law: str = "polach_exponential"
    publish_rate: float = 50.0
    derivative_window: float = 0.04
    min_vehicle_speed: float = 1.0
    stale_timeout: float = 0.3
    alignment_delay: float = 0.15
    slip_area_ratio: float | None = None
    shear_modulus: float = STEEL_SHEAR_MODULUS
    poisson_ratio: float = KALKER_POISSON_RATIO
    radius_calibration: bool = True
    radius_calibration_bound: float = 0.03
    effect: str = NO_EFFECT
    effects: tuple[str, ...] = ()
    wheel_speed_delay: float = 0.0
    vehicle_speed_delay: float = 0.0
    brake_torque_delay: float = 0.0
    other_axles: tuple[str, ...] = ()
    effect_parameters: Mapping[str, float] = field(default_factory=dict)
    law_prior: Mapping[str, float] = field(default_factory=dict)
    noise: SensorNoise = field(default_factory=SensorNoise)
    filter: FilterSettings = field(default_factory=FilterSettings)
    plausibility: PlausibilityLimits = field(default_factory=PlausibilityLimits)

    def __post_init__(self) -> None:
        if self.friction_law != AUTO and self.friction_law not in FRICTION_LAWS:
            known = ", ".join([AUTO, *sorted(FRICTION_LAWS)])
            raise ConfigurationError(f"unknown friction_law {self.friction_law!r}; known: {known}")
        names = tuple(dict.fromkeys(n for n in (self.effect, *self.effects) if n != NO_EFFECT))
        object.__setattr__(self, "effects", names)  # frozen: normalised once, here
        object.__setattr__(self, "effect", names[0] if names else NO_EFFECT)
        others = tuple(dict.fromkeys(str(a) for a in self.other_axles if a != NO_AXLES))
        object.__setattr__(self, "other_axles", others)
        for key in CHANNEL_DELAY_KEYS.values():  # the older form: a delay as effect parameter
            if key in self.effect_parameters and not getattr(self, key):
                object.__setattr__(self, key, float(self.effect_parameters[key]))
        for name in names:
            if name not in EFFECTS:
                known = ", ".join([NO_EFFECT, *EFFECTS])
                raise ConfigurationError(f"unknown effect {name!r}; known: {known}")
            effect = EFFECTS[name]
            if not effect.changes_prediction:  # the delays are fields of their own
                continue
            missing = [k for k in effect.keys if k not in self.effect_parameters]
            if missing:
                raise ConfigurationError(f"effect {name} needs {', '.join(missing)}")
            for p in (*effect.parameters, *effect.fixed):
                p.check(self.effect_parameters[p.name])

    @property
    def channel_delays(self) -> dict[str, float]:
        """Stamping delay [s] of each channel (:data:`CHANNEL_DELAY_KEYS`)."""
        return {c: float(getattr(self, k)) for c, k in CHANNEL_DELAY_KEYS.items()}

    def to_params(self) -> dict[str, Any]:
        """The flat parameter mapping :meth:`from_params` reads (ROS params file keys)."""
        params: dict[str, Any] = {
            f.name: getattr(self, f.name) for f in fields(self) if f.name not in _NESTED
        }
        params["effects"] = list(self.effects) or [NO_EFFECT]  # a ROS string array
        params["other_axles"] = list(self.other_axles) or [NO_AXLES]
        params |= {k: v for k, v in self.effect_parameters.items() if k not in params}
        params |= {f"{PRIOR_PREFIX}{k}": v for k, v in self.law_prior.items()}
        if params["slip_area_ratio"] is None:
            params["slip_area_ratio"] = 0.0
        params |= {f"{f.name}_noise": getattr(self.noise, f.name) for f in fields(SensorNoise)}
        params |= {f.name: getattr(self.filter, f.name) for f in fields(FilterSettings)}
        params |= {f.name: getattr(self.plausibility, f.name) for f in fields(PlausibilityLimits)}
        return params

    def prior_keys(self) -> list[str]:
        """``prior.<parameter>`` keys of the laws this configuration runs (NaN = unset)."""
        names = {p.name for law in self.laws for p in FRICTION_LAWS[law].parameters}
        return sorted(f"{PRIOR_PREFIX}{n}" for n in names | {"k_A", "k_S"})

    @property
    def laws(self) -> tuple[str, ...]:
        """The laws the bank runs."""
        return AUTO_CANDIDATES if self.friction_law == AUTO else (self.friction_law,)

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> EstimatorConfig:
        """Build from a flat parameter mapping; rig keys and unknown keys are ignored.

        Noise keys: wheel_speed_noise [rad/s], vehicle_speed_noise [m/s],
        brake_torque_noise [N m]; filter keys: the fields of FilterSettings.
        """
        top = {f.name for f in fields(cls)} - _NESTED
        kwargs: dict[str, Any] = {k: params[k] for k in top if k in params}
        kwargs["effects"] = tuple(str(n) for n in params.get("effects", ()))
        kwargs["other_axles"] = tuple(str(n) for n in params.get("other_axles", ()))
        names = {params.get("effect", NO_EFFECT), *kwargs["effects"]}
        wanted = set().union(*(_effect_keys(n) for n in names if n in EFFECTS)) - set(top)
        kwargs["effect_parameters"] = {k: float(params[k]) for k in wanted if k in params}
        kwargs["law_prior"] = {
            k[len(PRIOR_PREFIX) :]: float(v)
            for k, v in params.items()
            if k.startswith(PRIOR_PREFIX) and math.isfinite(float(v))
        }
        if kwargs.get("slip_area_ratio") is not None and kwargs["slip_area_ratio"] <= 0:
            kwargs["slip_area_ratio"] = None  # a ROS double cannot be None: <= 0 means "free"
        noise = {
            f.name: float(params[f"{f.name}_noise"])
            for f in fields(SensorNoise)
            if f"{f.name}_noise" in params
        }
        settings = {f.name: params[f.name] for f in fields(FilterSettings) if f.name in params}
        bounds = {f.name: params[f.name] for f in fields(PlausibilityLimits) if f.name in params}
        try:
            return cls(
                **kwargs,
                noise=SensorNoise(**noise),
                filter=FilterSettings(**settings),
                plausibility=PlausibilityLimits(**bounds),
            )
        except TypeError as err:
            raise ConfigurationError(f"estimator parameters: {err}") from None
