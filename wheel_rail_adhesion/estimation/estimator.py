"""The adhesion estimator: samples in, adhesion limits out — the one code path that the
ROS node and the offline replay both drive, sample by sample.

    Sample -> InputAligner -> MeasurementBuilder (per axle) -> LawBank (per axle) -> Estimate

Per axle, every publish period (``publish_rate``) yields either an
:class:`AdhesionEstimate` (the predicted adhesion limit with its sigma, the creepage where
it occurs, the current creepage and adhesion, the active law and its probability) or an
:class:`AxleStatus` saying why there is none (stale input, standstill, a gap).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

from wheel_rail_adhesion.config.keys import ESTIMATOR_KEYS
from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.contract import EstimateStatus, NoEstimateReason, RejectionReason
from wheel_rail_adhesion.errors import ConfigurationError
from wheel_rail_adhesion.estimation.alignment import AlignedSample, InputAligner
from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.estimation.law_bank import LawBank
from wheel_rail_adhesion.estimation.measurement import (
    AdhesionMeasurement,
    MeasurementBuilder,
    MeasurementStatus,
)
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate, AxleStatus, Output
from wheel_rail_adhesion.estimation.plausibility import PlausibilityGate
from wheel_rail_adhesion.estimation.radius_calibration import RadiusCalibration
from wheel_rail_adhesion.estimation.samples import (
    WHEEL_SPEED,
    Sample,
)
from wheel_rail_adhesion.estimation.settings import (
    AUTO,
    AUTO_CANDIDATES,
    CHANNEL_DELAY_KEYS,
    NO_EFFECT,
    PRIOR_PREFIX,
    EstimatorConfig,
)
from wheel_rail_adhesion.estimation.trust import LimitGuard
from wheel_rail_adhesion.physics.contact import (
    ContactPatch,
)
from wheel_rail_adhesion.physics.effects import EFFECTS, frictional_power
from wheel_rail_adhesion.physics.wheelset import Wheelset

__all__ = [
    "AUTO",
    "AUTO_CANDIDATES",
    "CHANNEL_DELAY_KEYS",
    "NO_EFFECT",
    "PRIOR_PREFIX",
    "AdhesionEstimate",
    "AdhesionEstimator",
    "AxleStatus",
    "EstimatorConfig",
    "Innovation",
    "Output",
    "make_aligner",
    "make_contact",
    "make_measurement_builder",
]
"""Public names; the settings are defined in :mod:`.settings` and re-exported here."""

EXCITATION_FRACTION = 0.5
"""The limit counts as excited once |s| has reached this fraction of s_opt [-]."""
LOW_CONFIDENCE = 0.1
"""Relative sigma of the limit above which the estimate is flagged low-confidence [-]."""
OTHER_AXLE_SAMPLES = "other_axle_samples"
"""Counter of the samples skipped as another estimator's (``other_axles``): not refusals."""


@dataclass(frozen=True, slots=True)
class Innovation:
    """One filter's innovation at a measurement: y = mu_meas - mu_predicted [-] (the
    one-step-ahead prediction error), its variance S, NIS = y^2/S, and whether the gate
    accepted it. Recorded when the estimator is built with ``record_innovations``: the
    truth-free score of :mod:`wheel_rail_adhesion.tuning.score`."""

    stamp: float
    axle: str
    friction_law: str
    innovation: float
    innovation_var: float
    nis: float
    accepted: bool


_TUNING_KEYS = frozenset(k.name for k in ESTIMATOR_KEYS if k.runtime)


def make_aligner(rig: RigParameters, config: EstimatorConfig) -> InputAligner:
    """The input aligner of ``rig``'s axles with the configured timing."""
    return InputAligner(
        rig.axles, alignment_delay=config.alignment_delay, stale_timeout=config.stale_timeout
    )


def make_measurement_builder(
    axle: str, rig: RigParameters, config: EstimatorConfig
) -> MeasurementBuilder:
    """The measurement builder of one axle: the wheelset of ``rig``, the configured rates."""
    wheelset = Wheelset(rig.wheel_radius, rig.wheel_inertia, rig.normal_load, rig.contacts_per_axle)
    return MeasurementBuilder(
        axle,
        wheelset,
        publish_rate=config.publish_rate,
        derivative_window=config.derivative_window,
        min_vehicle_speed=config.min_vehicle_speed,
        noise=config.noise,
    )


def make_contact(rig: RigParameters, config: EstimatorConfig) -> ContactPatch:
    """The contact patch of the rig sheet with the configured elastic constants."""
    return ContactPatch(
        rig.contact_semi_axis_a,
        rig.contact_semi_axis_b,
        rig.normal_load,
        shear_modulus=config.shear_modulus,
        poisson_ratio=config.poisson_ratio,
    )


class _Axle:
    """Measurement builder and law bank of one wheelset."""

    _effect_states: list[Any]
    _effect_stamp: float | None

    def __init__(self, name: str, rig: RigParameters, config: EstimatorConfig) -> None:
        self.builder = make_measurement_builder(name, rig, config)
        self.innovations: list[Innovation] | None = None
        self.normal_load = rig.normal_load
        self._build_model(rig, config)
        self.calibration = RadiusCalibration(
            bound=config.radius_calibration_bound,
            enabled=config.radius_calibration and "creepage_offset" not in config.effects,
        )
        self.guard = LimitGuard(self.bank.filters[0].gate, rig.normal_load)
        self._reset_effect()

    def _build_model(self, rig: RigParameters, config: EstimatorConfig) -> None:
        """The law bank and the effects of ``config`` (the effects on the prediction; the
        delays act on the stamps, before the aligner)."""
        contact = make_contact(rig, config)
        curves = [
            CreepCurve(law, contact, slip_area_ratio=config.slip_area_ratio, prior=config.law_prior)
            for law in config.laws
        ]
        self.bank = LawBank(curves, config.filter)
        self.effects = [EFFECTS[n] for n in config.effects if EFFECTS[n].changes_prediction]
        self.effect_parameters = dict(config.effect_parameters)
        self.model_in_use = _model_in_use(config)

    def adopt(
        self, rig: RigParameters, config: EstimatorConfig, states: Mapping[str, float], stamp: float
    ) -> None:
        """Run from now on with the effects and law prior of ``config``: a new bank, the
        effects' states as the live analysis left them at ``stamp`` [s]; the measurement
        window and the excitation seen so far are kept."""
        self._build_model(rig, config)
        self._reset_effect()
        self._effect_states = [
            states.get(e.name, s) for e, s in zip(self.effects, self._effect_states, strict=True)
        ]
        self._effect_stamp = stamp

    def _reset_effect(self) -> None:
        self._effect_states = [e.initial_state(self.effect_parameters) for e in self.effects]
        self._effect_stamp = None

    def reset(self) -> None:
        self.builder.reset()
        self.bank.reset()
        self.calibration.reset()
        self.guard.reset()
        self._reset_effect()

    def retune(self, config: EstimatorConfig) -> None:
        self.builder.noise = config.noise
        for f in self.bank.filters:
            f.retune(config.filter)

    def _apply_effect(self, m: AdhesionMeasurement) -> tuple[AdhesionMeasurement, float, float]:
        """Step the effects' states with the measured drivers: (measurement with the
        creepage the contact sees, creepage shift, friction scale). Several effects add
        their shifts and multiply their scales, as the analyser's model does."""
        if not self.effects:
            return m, 0.0, 1.0
        dt = 0.0 if self._effect_stamp is None else max(m.stamp - self._effect_stamp, 0.0)
        self._effect_stamp = m.stamp
        power = float(frictional_power(m.adhesion, self.normal_load, m.creepage, m.vehicle_speed))
        shift, scale = 0.0, 1.0
        for i, effect in enumerate(self.effects):
            self._effect_states[i], ds, ms = effect.step(
                self.effect_parameters,
                self._effect_states[i],
                dt,
                power=power,
                speed=m.vehicle_speed,
            )
            shift += ds
            scale *= ms
        return replace(m, creepage=m.creepage + shift), shift, scale

    def estimate(self, measured: AdhesionMeasurement) -> AdhesionEstimate:
        """The estimate after ``measured``: radius calibration, effects, the law bank's
        update and limit, the limit checked against the data (:mod:`.trust`)."""
        calibrated = self.calibration.correct(measured)
        m, shift, scale = self._apply_effect(calibrated)
        steps = self.bank.update(m, scale)
        if self.innovations is not None:
            self.innovations.extend(
                Innovation(m.stamp, m.axle, name, s.innovation, s.innovation_var, s.nis, s.accepted)
                for name, s in zip(self.bank.names, steps, strict=True)
            )
        surface_change = any(s.surface_change for s in steps)
        leading = steps[int(self.bank.probabilities.argmax())]
        self.guard.observe(m, leading.nis, surface_change, scale)
        bank = self.bank.limit(m.vehicle_speed, scale)
        trusted = self.guard.publish(bank.limit, scale)
        lim = trusted.limit
        if self.guard.peak_creepage_seen < EXCITATION_FRACTION * lim.optimal_creepage:
            status = EstimateStatus.NOT_EXCITED
        elif trusted.mismatch:
            status = EstimateStatus.MODEL_MISMATCH
        elif lim.adhesion_limit_std > LOW_CONFIDENCE * abs(lim.adhesion_limit):
            status = EstimateStatus.LOW_CONFIDENCE
        else:
            status = EstimateStatus.OK
        offset = self.calibration.creepage_offset
        return AdhesionEstimate(
            m.stamp,
            m.axle,
            m.vehicle_speed,
            measured.creepage,
            measured.adhesion,
            lim.adhesion_limit,
            lim.adhesion_limit_std,
            # s_opt on the declared radius, as the measured creepage: s_m = s/(1+e) + offset
            (lim.optimal_creepage - shift) * (1.0 - offset) + offset,
            lim.optimal_creepage_std * (1.0 - offset),
            bank.friction_law,
            bank.law_probability,
            status,
            surface_change,
            offset,
            *self.model_in_use,
        )


def _model_in_use(
    config: EstimatorConfig,
) -> tuple[tuple[str, ...], tuple[str, ...], tuple[float, ...]]:
    """(effects, calibration names, calibration values) of ``config`` as an estimate
    reports them: the declared effects in order; the parameters of those effects, then the
    non-zero channel delays [s], by key name."""
    keys = [
        k for name in config.effects for k in EFFECTS[name].keys if k in config.effect_parameters
    ]
    calibrations = {k: float(config.effect_parameters[k]) for k in keys}
    for key in CHANNEL_DELAY_KEYS.values():
        if delay := float(getattr(config, key)):
            calibrations[key] = delay
    return config.effects, tuple(calibrations), tuple(calibrations.values())


class AdhesionEstimator:
    """Estimator for every axle of a rig (see module docstring).

    ``counters`` counts, per reason, the samples refused (plausibility.REJECTION_REASONS:
    the gate's, the aligner's, 'spike'), the outputs made, the changes of surface
    detected ('surface_changes') and the samples of other estimators' axles skipped
    (:data:`OTHER_AXLE_SAMPLES`).
    """

    def __init__(
        self,
        rig: RigParameters,
        config: EstimatorConfig | None = None,
        *,
        record_innovations: bool = False,
    ) -> None:
        self.rig = rig
        self.config = config = config or EstimatorConfig()
        if owned := sorted(set(config.other_axles) & set(rig.axles)):
            raise ConfigurationError(
                f"other_axles names axles this estimator owns (axles): {', '.join(owned)}"
            )
        self._other_axles = frozenset(config.other_axles)
        self.aligner = make_aligner(rig, config)
        self.gate = PlausibilityGate(
            make_measurement_builder(rig.axles[0], rig, config).wheelset,
            config.plausibility,
            config.noise,
        )
        self._delays = {c: d for c, d in config.channel_delays.items() if d}
        self.axles = {name: _Axle(name, rig, config) for name in rig.axles}
        self.innovations: list[Innovation] | None = [] if record_innovations else None
        for axle in self.axles.values():
            axle.innovations = self.innovations
        self.counters: Counter[str] = Counter()
        self.last_rejection: str | None = None

    def reset(self) -> None:
        """Forget all state (the node calls this on a backward jump of the clock)."""
        self.aligner.reset()
        self.gate.reset()
        for axle in self.axles.values():
            axle.reset()
        self.counters["resets"] += 1

    def retune(self, params: Mapping[str, Any]) -> None:
        """Apply new noise / filter keys (the runtime tuning keys) keeping all state.

        Structural keys (law, rates, windows, contact) need a new estimator.
        """
        config = EstimatorConfig.from_params(self.config.to_params() | dict(params))
        old, new = self.config.to_params(), config.to_params()
        structural = {k for k, v in new.items() if k not in _TUNING_KEYS and v != old[k]}
        if structural:
            raise ConfigurationError(f"cannot change {', '.join(sorted(structural))} while running")
        for axle in self.axles.values():
            axle.retune(config)
        self.gate.retune(config.noise)
        self.config = config

    def adopt(
        self,
        params: Mapping[str, Any],
        *,
        axle: str,
        states: Mapping[str, float] | None = None,
        stamp: float | None = None,
    ) -> None:
        """Run ``axle`` from now on with the effects and law prior of ``params`` (keys as
        in model.yaml; the live analysis, :mod:`wheel_rail_adhesion.analysis.live`):
        counted as 'effects_adopted'. Delays act on the stamps and are not adopted live."""
        config = EstimatorConfig.from_params(self.config.to_params() | dict(params))
        delays = {k: getattr(self.config, k) for k in CHANNEL_DELAY_KEYS.values()}
        config = replace(config, **delays)
        self.axles[axle].adopt(self.rig, config, states or {}, stamp if stamp is not None else 0.0)
        self.config = config
        self.counters["effects_adopted"] += 1

    def add(self, sample: Sample) -> list[Output]:
        """Take one sample; return the estimates and statuses it completes."""
        return self._process(self._align(sample))

    def flush(self) -> list[Output]:
        """Process what the aligner still holds (end of a recording)."""
        return self._process(self.aligner.flush())

    def measurements(self, samples: Iterable[Sample], axle: str) -> Iterator[AdhesionMeasurement]:
        """The measurements of ``axle`` that :meth:`add` and :meth:`flush` would hand its
        filters over ``samples``: the estimator's own path up to the filters (sensor delay,
        alignment, restarts, spike rejection), for the offline analyser."""
        if axle not in self.axles:
            raise ValueError(f"unknown axle {axle!r}; the rig has {', '.join(self.axles)}")
        for sample in samples:
            yield from self._measurements_of(axle, self._align(sample))
        yield from self._measurements_of(axle, self.aligner.flush())

    def _align(self, sample: Sample) -> Sequence[AlignedSample]:
        """The aligned samples ``sample`` completes; a refused one is counted instead, one
        of another estimator's axles (``other_axles``) counted as skipped."""
        if sample.axle in self._other_axles:
            self.counters[OTHER_AXLE_SAMPLES] += 1
            return ()
        delay = self._delays.get(sample.channel) if self._delays else None
        if delay:  # the stamp describes stamp - delay
            sample = replace(sample, stamp=sample.stamp - delay)
        rejected = self.gate.check(sample)
        aligned: Sequence[AlignedSample] = ()
        if rejected is None:  # plausible: the aligner's turn
            result = self.aligner.add(sample)
            rejected, aligned = result.rejected, result.aligned
            if result.reset:
                self.gate.reset()
                self.gate.clock = sample.stamp
                for axle in self.axles.values():
                    axle.reset()
                self.counters["time_jumps"] += 1
        if rejected is not None:
            self.counters[rejected] += 1
            self.last_rejection = (
                f"{rejected}: {sample.channel} {sample.axle or ''} = {sample.value:.6g} "
                f"at {sample.stamp:.3f} s"
            )
            return ()
        return aligned

    def stale_axles(self, *, across_topics: bool = True) -> list[AxleStatus]:
        """Axles whose wheel speed has stopped while other data go on: behind the data
        clock by more than stale_timeout, or with ``across_topics`` False behind the
        newest wheel speed of any axle (the live node: one topic's delivery may lag the
        others' under load without any sensor being stale; a wheel-speed topic silent as
        a whole is the node's receive-time check)."""
        clock = self.aligner.clock
        if not across_topics:
            clock = max(map(self.aligner.last_wheel_speed_stamp, self.axles))
        out = []
        for name in self.axles:
            last = self.aligner.last_wheel_speed_stamp(name)
            if math.isfinite(clock) and clock - last > self.config.stale_timeout:
                out.append(AxleStatus(clock, name, NoEstimateReason.STALE, (WHEEL_SPEED,)))
        return out

    def _process(self, aligned: Sequence[AlignedSample]) -> list[Output]:
        out: list[Output] = []
        for a in aligned:
            m = self._measure(a)
            if isinstance(m, AdhesionMeasurement):
                estimate = self.axles[a.axle].estimate(m)
                out.append(estimate)
                self.counters["estimates"] += 1
                if estimate.surface_change:
                    self.counters["surface_changes"] += 1
            elif isinstance(m, MeasurementStatus):
                out.append(m)
                self.counters[m.reason] += 1
        return out

    def _measurements_of(
        self, axle: str, aligned: Sequence[AlignedSample]
    ) -> Iterator[AdhesionMeasurement]:
        for a in aligned:
            if a.axle == axle and isinstance(m := self._measure(a), AdhesionMeasurement):
                yield m

    def _measure(self, a: AlignedSample) -> AdhesionMeasurement | MeasurementStatus | None:
        """The axle's measurement builder on one aligned sample, its spikes counted."""
        builder = self.axles[a.axle].builder
        spikes = builder.rejected_spikes
        m = builder.add(a)
        if builder.rejected_spikes > spikes:
            self.counters[RejectionReason.SPIKE] += 1
        return m
