"""The inner loop of a slip controller: hold the measured creepage at a target with torque.

Braking (wheel-slide protection) and motoring (anti-slip) are one loop on magnitudes: the
creepage magnitude |s_m| with s_m = (V_m - omega_m*R)/V_m computed from the measured speeds
and the *declared* radius R (docs/bag-format.md), and the torque magnitude |T| that the brake
retards or the motor drives the wheel with. The contract's torque channel carries
T_b = +|T| braking and T_b = -|T| motoring. The law is a discrete PI

    e = s* - |s_m|,   |T| = K_p * e + K_i * sum(e * dt)          (PI, integral in torque)

clamped to [0, ``torque_max``] and rate-limited (apply and release rates); the integral is
back-calculated whenever the clamp or the rate limit act (anti-windup, Astrom & Hagglund
2006, Advanced PID Control, sec. 3.5). Gains from the linearised wheelset (docs/bag-format.md's
balance J domega/dt = n mu Q R - T_b with s = 1 - omega R/V): d|s|/dt = R/(J V) * (|T| -
n Q R |mu|), so K_p = J V omega_c / R puts the loop crossover at omega_c [rad/s] where the
creep curve is flat (near and past the adhesion peak, where the open wheelset is unstable)
and K_i = K_p * omega_i the PI corner at omega_i [rad/s]; both scheduled with V_m. Below
``min_speed`` the creepage is replaced by the slip speed over ``min_speed`` (creepage is
undefined at standstill), so the loop limits the slip speed there. The reference s* comes
from :mod:`.slip_target`.

Sources:
    Astrom K. J., Hagglund T. (2006): Advanced PID Control. ISA.
"""

from __future__ import annotations

from dataclasses import dataclass

BRAKING = "braking"
"""Mode of wheel-slide protection: the torque retards the wheel, creepage s > 0."""
MOTORING = "motoring"
"""Mode of anti-slip (traction) control: the torque drives the wheel, creepage s < 0."""
MODES = (BRAKING, MOTORING)


@dataclass(frozen=True)
class LoopParameters:
    """``sample_rate`` [Hz], ``crossover`` omega_c and ``integral_corner`` omega_i [rad/s],
    ``torque_max`` [N m] and ``torque_rate_limit`` [N m/s] of the actuator demand,
    ``min_speed`` [m/s] below which the slip speed is regulated."""

    sample_rate: float = 250.0
    crossover: float = 40.0
    integral_corner: float = 20.0
    torque_max: float = 40.0e3
    torque_rate_limit: float = 80.0e3
    release_rate_limit: float = 400.0e3
    min_speed: float = 1.0

    def __post_init__(self) -> None:
        for name in (
            "sample_rate",
            "crossover",
            "torque_max",
            "torque_rate_limit",
            "release_rate_limit",
            "min_speed",
        ):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"creepage loop: {name} must be positive")
        if self.integral_corner < 0.0:
            raise ValueError("creepage loop: integral_corner must be >= 0")


class CreepageLoop:
    """The PI creepage loop's state; call :meth:`update` once per controller period."""

    def __init__(
        self,
        parameters: LoopParameters,
        *,
        mode: str,
        declared_radius: float,
        wheel_inertia: float,
    ) -> None:
        if mode not in MODES:
            raise ValueError(f"creepage loop: mode must be one of {MODES}, got {mode!r}")
        self.parameters = parameters
        self.mode = mode
        self._radius = declared_radius
        self._inertia = wheel_inertia
        self._period = 1.0 / parameters.sample_rate
        self.integral = 0.0
        self.magnitude = 0.0

    def creepage_magnitude(self, wheel_speed: float, vehicle_speed: float) -> float:
        """|s_m| [-] in the loop's direction: (V - omega R)/V braking, (omega R - V)/V
        motoring, with V floored at ``min_speed`` (slip speed at low speed)."""
        slip_speed = vehicle_speed - wheel_speed * self._radius
        if self.mode == MOTORING:
            slip_speed = -slip_speed
        return slip_speed / max(abs(vehicle_speed), self.parameters.min_speed)

    def update(self, *, wheel_speed: float, vehicle_speed: float, target: float) -> float:
        """Torque on the contract's sign convention T_b [N m] (positive retards) from the
        measured omega [rad/s], V [m/s] and the target creepage magnitude s* >= 0 [-]."""
        p, dt = self.parameters, self._period
        error = target - self.creepage_magnitude(wheel_speed, vehicle_speed)
        speed = max(abs(vehicle_speed), p.min_speed)
        k_p = self._inertia * speed * p.crossover / self._radius
        integral = self.integral + k_p * p.integral_corner * error * dt
        wanted = k_p * error + integral
        demand = min(max(wanted, 0.0), p.torque_max)
        demand = min(
            max(demand, self.magnitude - p.release_rate_limit * dt),
            self.magnitude + p.torque_rate_limit * dt,
        )
        if demand != wanted:  # clamped or rate-limited: back-calculate the integral
            integral = demand - k_p * error
        self.integral, self.magnitude = integral, demand
        return demand if self.mode == BRAKING else -demand
