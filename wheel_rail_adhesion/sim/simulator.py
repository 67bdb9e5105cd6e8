"""Roller-rig simulator: a braked wheelset on a speed-controlled roller, in pure Python.

Model (all SI; n contacts per axle, Q normal load per contact, R_t the true rolling radius):

    wheelset   J * domega/dt = n * mu * Q * R_t - T_b                    (docs/bag-format.md)
    roller     m_r * dV/dt   = F_d - n * mu * Q,   m_r = I_r / R_r^2       (Newton, surface)
    drive      F_d = m_r * dV_ref/dt + k_p * (V_ref - V) + z,  dz/dt = k_i * (V_ref - V)
    actuator   dT_b/dt = (T_cmd - T_b) / tau_a                          (first-order lag)
    creepage   s = (V - omega * R_t) / V                                (docs/bag-format.md)
    adhesion   mu = mu(s, V; h, T)                  (:class:`~.rig_contact.RigContact`)
    effects    dT/dt, dh/dt                         (:mod:`~.rig_effects`)

The drive is a speed controller of finite stiffness: its proportional gain k_p [N s/m]
lets the roller droop under the braking force (the bundled recordings droop ~1 m/s at
full dry adhesion), an optional integral gain k_i [N/m] removes the droop, and the
set-point acceleration is fed forward. With ``prescribed`` the roller follows V_ref
exactly (an infinitely stiff drive). T_cmd comes from the PI slip controller
(:mod:`~.rig_control`) at its own sample rate.

Integration: fixed step dt (default 0.5 ms), linearly implicit (Rosenbrock-)Euler for the
stiff pair (omega, V) - y+ = y + (I - dt*Jac)^-1 * dt*f(y) (Hairer & Wanner, Solving ODEs
II, IV.7) with the Jacobian from the friction slopes dmu/ds and dmu/dV (finite
differences) - and explicit Euler for the slow states (actuator, drive integral,
temperature, layer; time constants >= 10 ms). The wheelset's own time constant
J*V/(n*Q*R^2*dmu/ds) is ~2 ms in the adhesion area; the linearly implicit step is
L-stable there and keeps steady states exact (f = 0 is a fixed point). The run records an
energy balance (drive work = brake + contact dissipation + kinetic energy change) whose
residual measures the integration error.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from wheel_rail_adhesion.bag.truth import TRUTH_COLUMNS as CONTRACT_TRUTH_COLUMNS
from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.estimation.samples import (
    BRAKE_TORQUE,
    CHANNELS,
    VEHICLE_SPEED,
    WHEEL_SPEED,
)
from wheel_rail_adhesion.physics.contact import ContactPatch
from wheel_rail_adhesion.sim.control import BrakeControllerParameters, SlipController
from wheel_rail_adhesion.sim.profiles import CreepageProfile, SpeedProfile, SupplySchedule
from wheel_rail_adhesion.sim.sensors import SensorSuite
from wheel_rail_adhesion.sim.true_contact import (
    POLACH_DRY,
    POLACH_WET,
    RigContact,
    SurfaceCondition,
)
from wheel_rail_adhesion.sim.true_effects import RigEffects

Array = NDArray[np.float64]

TRUTH_COLUMNS = (*CONTRACT_TRUTH_COLUMNS, "h", "T")
"""truth.csv columns: the eight of docs/bag-format.md, then the layer h [-] and the temperature
rise T [K] (the model's states)."""


@dataclass(frozen=True)
class RollerDrive:
    """The roller and its speed-controlled drive.

    ``radius`` R_r [m], ``inertia`` I_r [kg m^2] of rollers, shafts and motor reduced to
    the roller axis, ``speed_gain`` k_p [N s/m] and ``integral_gain`` k_i [N/m] of the
    drive's speed loop (surface force per speed error), ``prescribed`` for an infinitely
    stiff drive that follows the speed profile exactly.
    """

    radius: float = 0.5
    inertia: float = 400.0
    speed_gain: float = 5.0e4
    integral_gain: float = 0.0
    prescribed: bool = False

    def __post_init__(self) -> None:
        if not (self.radius > 0.0 and self.inertia > 0.0 and self.speed_gain > 0.0):
            raise ValueError("roller: radius, inertia and speed_gain must be positive")
        if self.integral_gain < 0.0:
            raise ValueError("roller: integral_gain must be >= 0")

    @property
    def equivalent_mass(self) -> float:
        """m_r = I_r/R_r^2 [kg]: the roller's inertia seen at its surface."""
        return self.inertia / self.radius**2


@dataclass(frozen=True)
class SimulationConfig:
    """Everything one simulated test needs; times in s from the start of the test.

    ``rig`` is the declared parameter sheet (what rig.yaml says); the true radius differs
    from it only with the ``creepage_offset`` effect. ``clean`` and ``contaminated`` are the
    two surface characteristics, ``supply`` the contaminant supply over time (dry 0, wet 1).
    ``clock_start`` [s] is the sensor clock (header.stamp) at t = 0.
    """

    rig: RigParameters
    speed: SpeedProfile
    creepage: CreepageProfile
    duration: float
    clean: SurfaceCondition = POLACH_DRY
    contaminated: SurfaceCondition = POLACH_WET
    supply: SupplySchedule = field(default_factory=SupplySchedule.dry)
    roller: RollerDrive = field(default_factory=RollerDrive)
    controller: BrakeControllerParameters = field(default_factory=BrakeControllerParameters)
    effects: RigEffects = field(default_factory=RigEffects)
    sensors: SensorSuite = field(default_factory=SensorSuite)
    time_step: float = 5.0e-4
    truth_rate: float = 200.0
    clock_start: float = 1_765_600_000.0
    seed: int = 0

    def __post_init__(self) -> None:
        if not self.duration > 0.0:
            raise ValueError(f"duration must be positive [s], got {self.duration!r}")
        if not 0.0 < self.time_step <= 2.0e-3:
            raise ValueError(
                "time_step must lie in (0, 2 ms]: the wheelset's time constant is ~2 ms"
            )
        for rate in (self.truth_rate, self.controller.sample_rate):
            ratio = 1.0 / (rate * self.time_step)
            if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
                raise ValueError(
                    f"rate {rate} Hz must divide the step rate {1.0 / self.time_step:g} Hz"
                )

    def scaled(self, duration: float) -> SimulationConfig:
        """The same test compressed or stretched to ``duration`` [s] (all profiles scaled)."""
        f = duration / self.duration
        return replace(
            self,
            duration=duration,
            speed=self.speed.scaled(f),
            creepage=self.creepage.scaled(f),
            supply=self.supply.scaled(f),
        )


@dataclass(frozen=True)
class ChannelRecord:
    """Messages of one channel, in stamp order: ``stamp`` (header.stamp) and ``receive``
    (bag receive time) [s from the start of the test; add the result's ``clock_start`` for
    the sensor clock] and ``value`` in the channel's unit."""

    stamp: Array
    receive: Array
    value: Array


@dataclass(frozen=True)
class SimulationResult:
    """Truth columns (:data:`TRUTH_COLUMNS`; ``t`` on the sensor clock [s]), the sensor
    messages per channel, the sensor clock at the start ``clock_start`` [s], the true
    rolling radius [m] and diagnostics (energy balance [J])."""

    truth: dict[str, Array]
    channels: dict[str, ChannelRecord]
    clock_start: float
    true_wheel_radius: float
    diagnostics: dict[str, float]


def simulate(config: SimulationConfig, *, seed: int | None = None) -> SimulationResult:
    """Run the test ``config`` (deterministic for a given ``seed``; default config.seed)."""
    seed = config.seed if seed is None else seed
    # independent streams, so that switching an effect does not reshuffle another's noise
    rng_control, *rng_channel = (
        np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(1 + len(CHANNELS))
    )
    history = _integrate(config, rng_control)
    truth = _truth(config, history)
    channels = {
        channel: _sample_channel(config, history, channel, rng)
        for channel, rng in zip(CHANNELS, rng_channel, strict=True)
    }
    return SimulationResult(
        truth, channels, config.clock_start, history.true_radius, history.diagnostics
    )


def build_contact(config: SimulationConfig) -> RigContact:
    """The true contact of the configured rig (patch from the rig sheet, effects)."""
    rig = config.rig
    patch = ContactPatch(rig.contact_semi_axis_a, rig.contact_semi_axis_b, rig.normal_load)
    return RigContact(
        patch,
        config.clean,
        config.contaminated,
        thermal=config.effects.thermal,
        speed_dependence=config.effects.speed_dependence,
    )


@dataclass
class _History:
    """States at every integration step (index k at t = k*dt)."""

    t: Array
    omega: Array
    speed: Array
    torque: Array
    layer: Array
    temperature: Array
    adhesion: Array
    true_radius: float
    contact: RigContact
    diagnostics: dict[str, float]


def _integrate(config: SimulationConfig, rng: np.random.Generator) -> _History:
    rig, roller, effects = config.rig, config.roller, config.effects
    contact = build_contact(config)
    n, Q, J = rig.contacts_per_axle, rig.normal_load, rig.wheel_inertia
    R = effects.creepage_offset.true_radius(rig.wheel_radius)
    m_r, k_p, k_i = roller.equivalent_mass, roller.speed_gain, roller.integral_gain
    contact_width = 2.0 * rig.contact_semi_axis_b
    band_area = contact_width * 2.0 * np.pi * roller.radius
    dt = config.time_step
    steps = round(config.duration / dt)
    t = np.arange(steps + 1, dtype=float) * dt
    v_ref, a_ref = config.speed.speed(t), config.speed.acceleration(t)
    supply = config.supply.supply(t)
    target, engaged = config.creepage.target(t), config.creepage.active(t)
    every = round(1.0 / (config.controller.sample_rate * dt))
    tau_a = config.controller.actuator_time_constant
    controller = SlipController(
        config.controller, declared_radius=rig.wheel_radius, wheel_inertia=J
    )
    wheel_spec, speed_spec = config.sensors.wheel_speed, config.sensors.vehicle_speed
    thermal, cleaning = effects.thermal, effects.cleaning

    omega_h, speed_h, torque_h, layer_h, temp_h, mu_h = (np.empty(steps + 1) for _ in range(6))
    power_in, power_out = np.empty(steps + 1), np.empty(steps + 1)
    omega, speed = v_ref[0] / R, v_ref[0]
    torque, command, z, temp = 0.0, 0.0, 0.0, 0.0
    layer = supply[0]
    ds, dv = 1e-7, 1e-4
    for k in range(steps + 1):
        if k % every == 0:  # the controller samples its own noisy sensors
            omega_m = float(wheel_spec.measure(np.array(omega), rng))
            speed_m = float(speed_spec.measure(np.array(speed), rng))
            command = controller.update(
                wheel_speed=omega_m,
                vehicle_speed=speed_m,
                target=float(target[k]),
                engaged=bool(engaged[k]),
            )
        s = (speed - omega * R) / speed
        mu = contact.adhesion_at(s, speed, layer, temp)
        mu_s = (contact.adhesion_at(s + ds, speed, layer, temp) - mu) / ds
        mu_v_at_s = (contact.adhesion_at(s, speed + dv, layer, temp) - mu) / dv
        drive = m_r * a_ref[k] + k_p * (v_ref[k] - speed) + z
        if roller.prescribed:
            drive = m_r * a_ref[k] + n * mu * Q
        power = mu * Q * s * speed  # frictional power of one contact [W]
        omega_h[k], speed_h[k], torque_h[k], layer_h[k], temp_h[k], mu_h[k] = (
            omega,
            speed,
            torque,
            layer,
            temp,
            mu,
        )
        power_in[k] = drive * speed
        power_out[k] = torque * omega + n * power
        if k == steps:
            break
        # stiff pair (omega, V): linearly implicit Euler
        f_w = (n * mu * Q * R - torque) / J
        f_v = (drive - n * mu * Q) / m_r
        mu_w = -mu_s * R / speed  # dmu/domega
        mu_v = mu_s * omega * R / speed**2 + mu_v_at_s  # dmu/dV
        j_ww, j_wv = n * Q * R * mu_w / J, n * Q * R * mu_v / J
        if roller.prescribed:
            d_speed = v_ref[k + 1] - speed
            d_omega = dt * (f_w + j_wv * d_speed) / (1.0 - dt * j_ww)
        else:
            j_vw, j_vv = -n * Q * mu_w / m_r, (-k_p - n * Q * mu_v) / m_r
            a11, a12, a21, a22 = 1.0 - dt * j_ww, -dt * j_wv, -dt * j_vw, 1.0 - dt * j_vv
            det = a11 * a22 - a12 * a21
            d_omega = dt * (a22 * f_w - a12 * f_v) / det
            d_speed = dt * (a11 * f_v - a21 * f_w) / det
        # slow states: explicit Euler
        z += dt * k_i * (v_ref[k] - speed)
        torque += dt * (command - torque) / tau_a
        temp += dt * thermal.temperature_rate(temp, power)
        if cleaning.enabled:
            layer += dt * cleaning.layer_rate(
                layer, supply[k], power, band_area=band_area, swept_area_rate=contact_width * speed
            )
            layer = min(max(layer, 0.0), 1.0)
        else:
            layer = supply[k + 1]
        omega += d_omega
        speed += d_speed

    kinetic = 0.5 * J * omega_h**2 + 0.5 * m_r * speed_h**2
    work_in = float(np.trapezoid(power_in, t))
    work_out = float(np.trapezoid(power_out, t))
    diagnostics = {
        "drive_work": work_in,
        "dissipated_work": work_out,
        "kinetic_energy_change": float(kinetic[-1] - kinetic[0]),
        "energy_residual": float(kinetic[-1] - kinetic[0] - (work_in - work_out)),
    }
    return _History(t, omega_h, speed_h, torque_h, layer_h, temp_h, mu_h, R, contact, diagnostics)


def _truth(config: SimulationConfig, history: _History) -> dict[str, Array]:
    every = round(1.0 / (config.truth_rate * config.time_step))
    index = np.arange(0, history.t.size, every)
    speed, omega = history.speed[index], history.omega[index]
    layer, temp = history.layer[index], history.temperature[index]
    mu_max, s_opt = history.contact.limit(speed, layer, temp)
    columns = {
        "t": config.clock_start + history.t[index],
        "V": speed,
        "omega": omega,
        "Tb": history.torque[index],
        "s": (speed - omega * history.true_radius) / speed,
        "mu": history.adhesion[index],
        "mu_max": mu_max,
        "s_opt": s_opt,
        "h": layer,
        "T": temp,
    }
    return {name: columns[name] for name in TRUTH_COLUMNS}


def _sample_channel(
    config: SimulationConfig, history: _History, channel: str, rng: np.random.Generator
) -> ChannelRecord:
    """Sample ``channel`` on its own clock; stamps include the ``sensor_delay`` effect."""
    spec = config.sensors.spec(channel)
    times = spec.sample_times(config.duration, rng)
    source = {
        WHEEL_SPEED: history.omega,
        VEHICLE_SPEED: history.speed,
        BRAKE_TORQUE: history.torque,
    }[channel]
    values = spec.measure(np.interp(times, history.t, source), rng)
    stamps = times + config.effects.sensor_delay.delay_of(channel)
    receive = stamps + spec.receive_latency(times.size, rng)
    return ChannelRecord(stamps, receive, values)
