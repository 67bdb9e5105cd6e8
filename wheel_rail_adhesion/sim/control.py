"""The rig's brake controller: a discrete PI slip controller on the measured creepage.

The controller samples wheel speed and roller speed at its own rate (with the sensors'
noise and quantisation), computes the creepage with the *declared* rolling radius, as a
rig would, and sets the brake-torque demand

    e = s* - s_m,   T_cmd = K_p * e + K_i * sum(e * dt)       (PI, integral in torque)

clamped to [0, ``torque_max``] for braking (s* >= 0) and to [-``torque_max``, 0] for
traction (s* < 0: a negative brake torque is the motor's drive torque, the wheel runs
faster than the roller, s < 0, mu < 0; docs/bag-format.md's sign convention), and changed by at
most ``torque_rate_limit`` per second; the actuator follows the demand with a first-order
lag (``actuator_time_constant``, integrated by the simulator). The gains follow from the
linearised wheelset: with s = 1 - omega*R/V, ds/dt = R/(J*V) * (T_b - n*Q*R*mu)
(docs/bag-format.md's balance), a proportional gain K_p = J*V*omega_c/R gives the loop
crossover omega_c [rad/s] where the friction slope is small (near and past the adhesion
peak, where the falling branch makes the open wheelset unstable), and K_i = K_p*omega_i
puts the PI corner at omega_i [rad/s]. Gains are scheduled with the measured speed V_m. On
the steep adhesion branch the loop is integral-dominated and slower (crossover
~K_i/(n*Q*R*dmu/ds), ~1 rad/s dry), which is the behaviour of a PI slip controller: the
creepage target is followed with some lag there.

Anti-windup: the integral is set back to the applied demand minus the proportional part
whenever clamping or the rate limit act (back-calculation). While disengaged the demand
ramps to zero at the rate limit (from either sign) and the integral follows it (bumpless
re-engagement).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheel_rail_adhesion.physics.wheelset import creepage


@dataclass(frozen=True)
class BrakeControllerParameters:
    """Brake controller and actuator: ``sample_rate`` [Hz], ``crossover`` omega_c and
    ``integral_corner`` omega_i [rad/s], ``torque_max`` [N m], ``torque_rate_limit``
    [N m/s], ``actuator_time_constant`` [s]."""

    sample_rate: float = 200.0
    crossover: float = 40.0
    integral_corner: float = 10.0
    torque_max: float = 40.0e3
    torque_rate_limit: float = 60.0e3
    actuator_time_constant: float = 0.010

    def __post_init__(self) -> None:
        for name in (
            "sample_rate",
            "crossover",
            "torque_max",
            "torque_rate_limit",
            "actuator_time_constant",
        ):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"brake controller: {name} must be positive")
        if self.integral_corner < 0.0:
            raise ValueError("brake controller: integral_corner must be >= 0")


class SlipController:
    """The PI slip controller's state; call :meth:`update` once per controller period."""

    def __init__(
        self,
        parameters: BrakeControllerParameters,
        *,
        declared_radius: float,
        wheel_inertia: float,
    ) -> None:
        self.parameters = parameters
        self._radius = declared_radius
        self._inertia = wheel_inertia
        self._period = 1.0 / parameters.sample_rate
        self.integral = 0.0
        self.command = 0.0

    def measured_creepage(self, wheel_speed: float, vehicle_speed: float) -> float:
        """s_m = (V_m - omega_m*R_declared)/V_m [-] (docs/bag-format.md)."""
        return creepage(vehicle_speed, wheel_speed, self._radius)

    def update(
        self, *, wheel_speed: float, vehicle_speed: float, target: float, engaged: bool
    ) -> float:
        """New torque demand [N m] from measured omega [rad/s], V [m/s] and target s* [-]."""
        p, dt = self.parameters, self._period
        max_step = p.torque_rate_limit * dt
        if not engaged:
            self.command = math.copysign(max(abs(self.command) - max_step, 0.0), self.command)
            self.integral = self.command
            return self.command
        error = target - self.measured_creepage(wheel_speed, vehicle_speed)
        k_p = self._inertia * abs(vehicle_speed) * p.crossover / self._radius
        integral = self.integral + k_p * p.integral_corner * error * dt
        wanted = k_p * error + integral
        low, high = (-p.torque_max, 0.0) if target < 0.0 else (0.0, p.torque_max)
        demand = min(max(wanted, low), high)
        demand = min(max(demand, self.command - max_step), self.command + max_step)
        if demand != wanted:  # clamped or rate-limited: back-calculate the integral
            integral = demand - k_p * error
        self.integral = integral
        self.command = demand
        return demand
