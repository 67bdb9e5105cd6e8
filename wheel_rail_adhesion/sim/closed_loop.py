"""Closed-loop rig: a slip controller braking or driving a wheelset, the estimator in the loop.

A flywheel roller rig, the kind that tests wheel-slide protection (UIC 541-05): the roller's
inertia reduced to its surface is the vehicle's mass per axle, m_e, so the surface speed V
follows the vehicle's equation of motion instead of a speed profile. All SI; n contacts per
axle, Q normal load per contact, R_t the true rolling radius:

    wheelset   J * domega/dt = n * mu * Q * R_t - T_b                   (docs/bag-format.md)
    vehicle    m_e * dV/dt   = - n * mu * Q                              (Newton, no drive)
    actuator   dT_b/dt = (T_cmd - T_b) / tau_a                           (first-order lag)
    creepage   s = (V - omega * R_t) / V                                 (docs/bag-format.md)
    adhesion   mu = mu(s, V; h, T)             (:class:`~.true_contact.RigContact`)

Braking (T_b > 0, s > 0) is wheel-slide protection, motoring (T_b < 0, s < 0) anti-slip
control. The contaminant supply is switched by the distance run (``WetPatches``: a dry ->
wet -> dry stretch of track), and the undeclared effects of
:mod:`~wheel_rail_adhesion.sim.true_effects` act as in the rig simulator: the layer cleaned
by the frictional power (``cleaning``), a worn wheel (``creepage_offset``, R_t below the
declared radius) and a late channel (``sensor_delay``). (omega, V) are integrated linearly
implicitly as in :mod:`~wheel_rail_adhesion.sim.simulator` (Hairer & Wanner, Solving ODEs II,
IV.7), the actuator and the layer explicitly.

Sensors follow the bag contract (:class:`~wheel_rail_adhesion.sim.sensors.SensorSuite`:
rates, noise, quantisation, jitter, drops, receive latency). Each reading reaches the
estimator at its receive time, through ``AdhesionEstimator.add(sample)`` - the node's path -
and each estimate reaches the controller when it is made. The controller samples its own
wheel and vehicle speed sensors at its rate and sets the torque through
:class:`~wheel_rail_adhesion.control.creepage_loop.CreepageLoop`, its target from one of
three sources: the estimate (``estimator_guided``, the dry-tuned constant its
commissioning fallback), a constant tuned for dry rail (``fixed_creepage``), or the truth
(``oracle``: the true optimum at the present speed and surface, as the controller measures
creepage).
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from wheel_rail_adhesion.control.creepage_loop import (
    BRAKING,
    MOTORING,
    CreepageLoop,
    LoopParameters,
)
from wheel_rail_adhesion.control.slip_target import (
    EstimateGuidedTarget,
    FixedTarget,
    TargetParameters,
)
from wheel_rail_adhesion.estimation.estimator import AdhesionEstimator, EstimatorConfig
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate
from wheel_rail_adhesion.estimation.samples import (
    BRAKE_TORQUE,
    CHANNELS,
    VEHICLE_SPEED,
    WHEEL_SPEED,
    Sample,
)
from wheel_rail_adhesion.physics.contact import ContactPatch
from wheel_rail_adhesion.sim.scenarios import BUNDLED_RIG, KMH
from wheel_rail_adhesion.sim.sensors import SensorSuite
from wheel_rail_adhesion.sim.simulator import RollerDrive
from wheel_rail_adhesion.sim.true_contact import POLACH_DRY, POLACH_WET, RigContact
from wheel_rail_adhesion.sim.true_effects import (
    RigCleaning,
    RigCreepageOffset,
    RigEffects,
    RigSensorDelay,
)

Array = NDArray[np.float64]

ESTIMATOR_GUIDED = "estimator_guided"
FIXED_CREEPAGE = "fixed_creepage"
ORACLE = "oracle"
CONTROLLERS = (ESTIMATOR_GUIDED, FIXED_CREEPAGE, ORACLE)
"""The three creepage-target sources compared on every scenario."""

WHEEL_LOCK_CREEPAGE = 0.3
"""|s| above which the wheel counts as locking (sliding) [-]."""
WHEEL_LOCK_TIME = 0.5
"""Time above :data:`WHEEL_LOCK_CREEPAGE` that counts as a wheel lock [s]."""
PHASE_SPEED = 5.0 * KMH
"""Speed [m/s] that bounds the evaluated phase at the slow end: braking ends there (the
wheel-slide protection hands over to the standstill brake), motoring is evaluated from
there on (creepage is undefined at standstill and the estimator idles below 1 m/s)."""
ORACLE_RATE = 50.0
"""Rate [Hz] at which the oracle reads the true optimum (the estimator's publish rate)."""
CLOCK_START = 1_765_600_000.0
"""Sensor clock (header.stamp) at t = 0 [s]."""


@dataclass(frozen=True)
class WetPatches:
    """Contaminant supply by distance run x [m]: 1 (wet) on each ``(start, end)`` [m]."""

    patches: tuple[tuple[float, float], ...] = ()

    def supply(self, distance: float) -> float:
        """h_s(x) [-]."""
        return 1.0 if any(a <= distance < b for a, b in self.patches) else 0.0


def undeclared_effects() -> RigEffects:
    """The effects every demo run has and nothing declares: the layer cleaned by the
    contact's power (defaults), a worn wheel 0.3 % (1.4 mm) under the declared radius, and
    the brake-torque channel stamped 20 ms late."""
    return RigEffects(
        cleaning=RigCleaning(enabled=True),
        creepage_offset=RigCreepageOffset(enabled=True, radius_error=-0.003),
        sensor_delay=RigSensorDelay(enabled=True, channel=BRAKE_TORQUE, delay=0.02),
    )


@dataclass(frozen=True)
class LoopScenario:
    """One closed-loop test: ``mode`` (braking/motoring) from ``initial_speed`` to
    ``end_speed`` [m/s], ``patches``, ``effects``, ``equivalent_mass`` m_e [kg],
    actuator lag ``actuator_time_constant`` [s], at most ``max_duration`` [s]."""

    name: str
    mode: str
    initial_speed: float
    end_speed: float
    patches: WetPatches
    effects: RigEffects = field(default_factory=undeclared_effects)
    equivalent_mass: float = 2.0 * BUNDLED_RIG.normal_load / 9.81
    actuator_time_constant: float = 0.01
    max_duration: float = 60.0
    seed: int = 0


_AXLE_MASS = 2.0 * BUNDLED_RIG.normal_load / 9.81

DEMO_SCENARIOS = (
    LoopScenario(
        "braking_200kmh", BRAKING, 200.0 * KMH, PHASE_SPEED, WetPatches(((150.0, 400.0),)), seed=1
    ),
    LoopScenario(
        "braking_120kmh", BRAKING, 120.0 * KMH, PHASE_SPEED, WetPatches(((60.0, 160.0),)), seed=2
    ),
    LoopScenario(
        "motoring_0_80kmh",
        MOTORING,
        0.5,
        80.0 * KMH,
        WetPatches(((60.0, 200.0),)),
        equivalent_mass=4.0 * _AXLE_MASS,
        seed=3,
    ),
)
"""The demo: braking from 200 and 120 km/h (a multiple unit, every axle braked: m_e = the
axle's share 2Q/g) and motoring 0 -> 80 km/h (a locomotive hauling a train: m_e = 4 axle
shares), each over dry -> wet -> dry with :func:`undeclared_effects`."""


@dataclass(frozen=True)
class LoopMetrics:
    """What a controller achieved over the phase (see :func:`loop_metrics`)."""

    adhesion_utilisation: float
    stopping_distance_m: float
    max_creepage: float
    wheel_lock: bool


@dataclass(frozen=True)
class LoopRun:
    """Trace at the controller rate: ``t`` [s], ``V`` [m/s], ``x`` [m], true ``s`` [-],
    ``s_measured`` (the controller's, magnitude) and ``target`` [-], true ``mu``, ``mu_max``
    and ``s_opt`` [-] (magnitudes), ``torque`` T_b [N m], ``estimate_limit`` and
    ``estimate_s_opt`` [-] (NaN without an estimate), ``phase`` mask; ``metrics``; the
    estimator's counters."""

    scenario: str
    controller: str
    trace: dict[str, Array]
    metrics: LoopMetrics
    counters: dict[str, int]


def build_contact(scenario: LoopScenario) -> RigContact:
    """The true contact of the bundled rig with Polach's dry and wet conditions."""
    rig = BUNDLED_RIG
    patch = ContactPatch(rig.contact_semi_axis_a, rig.contact_semi_axis_b, rig.normal_load)
    e = scenario.effects
    return RigContact(
        patch, POLACH_DRY, POLACH_WET, thermal=e.thermal, speed_dependence=e.speed_dependence
    )


def dry_tuned_creepage(scenario: LoopScenario, *, points: int = 24) -> float:
    """The constant creepage [-] with the best utilisation on dry rail with a nominal wheel
    over the scenario's speed range (speeds weighted evenly, as at constant acceleration):
    the fixed-creepage controller as a commissioning engineer would tune it on a dry rig."""
    contact = build_contact(scenario)
    low, high = sorted((max(scenario.initial_speed, PHASE_SPEED), scenario.end_speed))
    speeds = np.linspace(low, high, points)
    mu_max, _ = contact.limit(speeds, 0.0, 0.0)
    candidates = np.geomspace(0.003, 0.2, 200)
    mu = contact.adhesion(candidates[:, None], speeds[None, :], 0.0)
    utilisation = mu.mean(axis=1) / mu_max.mean()
    return float(candidates[int(np.argmax(utilisation))])


class LoopPlant:
    """The rig's state (omega [rad/s], V [m/s], distance x [m], T_b [N m], layer h [-],
    temperature rise T [K]) and its integration step (module docstring)."""

    def __init__(self, scenario: LoopScenario) -> None:
        rig, effects = BUNDLED_RIG, scenario.effects
        self.scenario = scenario
        self.contact = build_contact(scenario)
        self.true_radius = effects.creepage_offset.true_radius(rig.wheel_radius)
        self.radius_error = self.true_radius / rig.wheel_radius - 1.0
        self._width = 2.0 * rig.contact_semi_axis_b
        self._band_area = self._width * 2.0 * np.pi * RollerDrive().radius
        self.speed, self.distance, self.torque, self.temperature = (
            scenario.initial_speed,
            0.0,
            0.0,
            0.0,
        )
        self.omega = self.speed / self.true_radius
        self.layer = scenario.patches.supply(0.0)

    @property
    def creepage(self) -> float:
        """True creepage s = (V - omega R_t)/V [-]."""
        return (self.speed - self.omega * self.true_radius) / self.speed

    @property
    def finished(self) -> bool:
        """The speed has reached the scenario's ``end_speed``."""
        sc = self.scenario
        return self.speed <= sc.end_speed if sc.mode == BRAKING else self.speed >= sc.end_speed

    def optimal_measured_creepage(self) -> float:
        """The true optimal creepage magnitude at the present speed and surface, as the
        controller measures creepage (declared radius): the oracle's target [-]."""
        _, s_opt = self.contact.limit(self.speed, self.layer, self.temperature)
        e = self.radius_error
        signed = float(s_opt) if self.scenario.mode == BRAKING else -float(s_opt)
        measured = (signed + e) / (1.0 + e)
        return measured if self.scenario.mode == BRAKING else -measured

    def step(self, command: float, dt: float) -> None:
        """Advance by ``dt`` [s] with the torque demand ``command`` [N m] (contract sign)."""
        rig, sc = BUNDLED_RIG, self.scenario
        n, Q, J, R = rig.contacts_per_axle, rig.normal_load, rig.wheel_inertia, self.true_radius
        m_e, omega, speed, s = sc.equivalent_mass, self.omega, self.speed, self.creepage
        ds, dv = 1e-7, 1e-4
        mus = self.contact.adhesion(
            np.array([s, s + ds, s]),
            np.array([speed, speed, speed + dv]),
            self.layer,
            self.temperature,
        )
        mu = float(mus[0])
        mu_s, mu_v_at_s = (mus[1] - mu) / ds, (mus[2] - mu) / dv
        f_w = (n * mu * Q * R - self.torque) / J
        f_v = -n * mu * Q / m_e
        mu_w = -mu_s * R / speed
        mu_v = mu_s * omega * R / speed**2 + mu_v_at_s
        j_ww, j_wv = n * Q * R * mu_w / J, n * Q * R * mu_v / J
        j_vw, j_vv = -n * Q * mu_w / m_e, -n * Q * mu_v / m_e
        a11, a12, a21, a22 = 1.0 - dt * j_ww, -dt * j_wv, -dt * j_vw, 1.0 - dt * j_vv
        det = a11 * a22 - a12 * a21
        power = abs(mu * Q * s * speed)  # frictional power of one contact [W]
        self.torque += dt * (command - self.torque) / sc.actuator_time_constant
        cleaning = sc.effects.cleaning
        supply = sc.patches.supply(self.distance)
        if cleaning.enabled:
            self.layer += dt * cleaning.layer_rate(
                self.layer,
                supply,
                power,
                band_area=self._band_area,
                swept_area_rate=self._width * speed,
            )
            self.layer = min(max(self.layer, 0.0), 1.0)
        else:
            self.layer = supply
        self.temperature += dt * sc.effects.thermal.temperature_rate(self.temperature, power)
        self.distance += dt * speed
        self.omega += dt * (a22 * f_w - a12 * f_v) / det
        self.speed += dt * (a11 * f_v - a21 * f_w) / det


def run_loop(
    scenario: LoopScenario,
    controller: str,
    *,
    time_step: float = 2.0e-3,
    loop: LoopParameters | None = None,
    estimator_config: EstimatorConfig | None = None,
    max_duration: float | None = None,
) -> LoopRun:
    """Run ``scenario`` with the target source ``controller`` (one of :data:`CONTROLLERS`)."""
    if controller not in CONTROLLERS:
        raise ValueError(f"unknown controller {controller!r}; known: {', '.join(CONTROLLERS)}")
    rig, effects, dt = BUNDLED_RIG, scenario.effects, time_step
    loop = loop or LoopParameters()
    plant = LoopPlant(scenario)
    duration = max_duration or scenario.max_duration
    every = round(1.0 / (loop.sample_rate * dt))
    oracle_every = round(1.0 / (ORACLE_RATE * dt))
    if abs(every * dt * loop.sample_rate - 1.0) > 1e-9:
        raise ValueError("the controller's sample rate must divide the step rate")

    rngs = [np.random.default_rng(s) for s in np.random.SeedSequence(scenario.seed).spawn(5)]
    rng_control, rng_channels = rngs[0], dict(zip(CHANNELS, rngs[1:4], strict=True))
    sensors = SensorSuite()
    schedule = {c: sensors.spec(c).sample_times(duration, rng_channels[c]) for c in CHANNELS}
    cursor = dict.fromkeys(CHANNELS, 0)
    pending: list[tuple[float, int, Sample]] = []
    axle = rig.axles[0]
    guided = controller == ESTIMATOR_GUIDED
    estimator = AdhesionEstimator(rig, estimator_config or EstimatorConfig()) if guided else None
    commissioning = dry_tuned_creepage(scenario)
    source: EstimateGuidedTarget | FixedTarget = (
        EstimateGuidedTarget(TargetParameters(fallback_creepage=commissioning))
        if guided
        else FixedTarget(commissioning)
    )
    creepage_loop = CreepageLoop(
        loop, mode=scenario.mode, declared_radius=rig.wheel_radius, wheel_inertia=rig.wheel_inertia
    )
    command, oracle_target, serial = 0.0, 0.0, 0
    previous = (0.0, plant.omega, plant.speed, plant.torque)
    estimate: AdhesionEstimate | None = None
    rows: list[tuple[float, ...]] = []
    for k in range(round(duration / dt) + 1):
        t = k * dt
        if estimator is not None:  # sensors -> estimator, each reading at its receive time
            now_state = (t, plant.omega, plant.speed, plant.torque)
            for channel in CHANNELS:
                times, i, spec = schedule[channel], cursor[channel], sensors.spec(channel)
                while i < times.size and times[i] <= t:
                    value = _between(previous, now_state, times[i], channel)
                    reading = float(spec.measure(np.array(value), rng_channels[channel]))
                    stamp = times[i] + effects.sensor_delay.delay_of(channel)
                    receive = stamp + float(spec.receive_latency(1, rng_channels[channel])[0])
                    name = None if channel == VEHICLE_SPEED else axle
                    sample = Sample(CLOCK_START + stamp, channel, name, reading)
                    heapq.heappush(pending, (receive, serial, sample))
                    serial, i = serial + 1, i + 1
                cursor[channel] = i
            while pending and pending[0][0] <= t:
                for out in estimator.add(heapq.heappop(pending)[2]):
                    if getattr(out, "axle", axle) == axle:
                        source.observe(out, t)
                        if isinstance(out, AdhesionEstimate):
                            estimate = out
            previous = now_state
        if controller == ORACLE and k % oracle_every == 0:
            oracle_target = min(plant.optimal_measured_creepage(), 0.28)
        if k % every == 0:
            wheel_m = float(sensors.wheel_speed.measure(np.array(plant.omega), rng_control))
            speed_m = float(sensors.vehicle_speed.measure(np.array(plant.speed), rng_control))
            target = oracle_target if controller == ORACLE else source.target(t, every * dt)
            command = creepage_loop.update(
                wheel_speed=wheel_m, vehicle_speed=speed_m, target=target
            )
            rows.append(
                (
                    t,
                    plant.speed,
                    plant.distance,
                    plant.creepage,
                    creepage_loop.creepage_magnitude(wheel_m, speed_m),
                    target,
                    plant.layer,
                    plant.temperature,
                    plant.torque,
                    abs(estimate.adhesion_limit) if estimate else np.nan,
                    abs(estimate.optimal_creepage) if estimate else np.nan,
                )
            )
        if plant.finished:
            break
        plant.step(command, dt)

    trace = _trace(rows, plant.contact)
    counters = dict(estimator.counters) if estimator is not None else {}
    return LoopRun(scenario.name, controller, trace, loop_metrics(trace, scenario), counters)


def _between(
    a: tuple[float, float, float, float],
    b: tuple[float, float, float, float],
    t: float,
    channel: str,
) -> float:
    """The channel's true value at ``t`` [s] between two states (t, omega, V, T_b)."""
    column = {WHEEL_SPEED: 1, VEHICLE_SPEED: 2, BRAKE_TORQUE: 3}[channel]
    if b[0] <= a[0]:
        return b[column]
    w = (t - a[0]) / (b[0] - a[0])
    return (1.0 - w) * a[column] + w * b[column]


def _trace(rows: list[tuple[float, ...]], contact: RigContact) -> dict[str, Array]:
    names: tuple[str, ...] = ("t", "V", "x", "s", "s_measured", "target", "h", "T", "torque")
    names += ("estimate_limit", "estimate_s_opt")
    data = np.array(rows, dtype=float)
    trace = {name: data[:, i] for i, name in enumerate(names)}
    mu_max, s_opt = contact.limit(trace["V"], trace["h"], trace["T"])
    trace["mu"] = np.abs(contact.adhesion(trace["s"], trace["V"], trace["h"], trace["T"]))
    trace["mu_max"], trace["s_opt"] = np.asarray(mu_max), np.asarray(s_opt)
    return trace


def phase_mask(trace: dict[str, Array], scenario: LoopScenario) -> NDArray[np.bool_]:
    """Samples of the evaluated phase: braking from the start until ``end_speed``,
    motoring from :data:`PHASE_SPEED` until ``end_speed``."""
    speed = trace["V"]
    if scenario.mode == BRAKING:
        return speed > scenario.end_speed
    return (speed >= PHASE_SPEED) & (speed < scenario.end_speed)


def loop_metrics(trace: dict[str, Array], scenario: LoopScenario) -> LoopMetrics:
    """Utilisation = mean transmitted |mu| / mean true mu_max over the phase; distance run
    over the phase [m] (braking: the stopping distance down to ``end_speed``); the largest
    true |s| of the run; wheel lock = |s| > :data:`WHEEL_LOCK_CREEPAGE` for longer than
    :data:`WHEEL_LOCK_TIME` without a break."""
    phase = phase_mask(trace, scenario)
    if not phase.any():
        raise ValueError(f"{scenario.name}: the run never entered its phase")
    utilisation = float(trace["mu"][phase].mean() / trace["mu_max"][phase].mean())
    x = trace["x"][phase]
    creepage = np.abs(trace["s"])
    period = float(np.median(np.diff(trace["t"]))) if trace["t"].size > 1 else 0.0
    run, longest = 0, 0
    for above in creepage > WHEEL_LOCK_CREEPAGE:
        run = run + 1 if above else 0
        longest = max(longest, run)
    return LoopMetrics(
        adhesion_utilisation=utilisation,
        stopping_distance_m=float(x[-1] - x[0]),
        max_creepage=float(creepage.max()),
        wheel_lock=longest * period > WHEEL_LOCK_TIME,
    )
