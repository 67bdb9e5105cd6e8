"""Kalker's FASTSIM on an elliptic Hertz contact, with slip-dependent friction.

Kalker's simplified theory (Kalker 1982, "A fast algorithm for the simplified theory of
rolling contact", Vehicle System Dynamics 11; Kalker 1990, ch. 3) replaces the elastic
half-space by independent springs of flexibility

    L1 = 8a/(3 c11 G),  L2 = 8a/(3 c22 G),  L3 = pi a sqrt(a/b)/(4 c23 G)      [m/Pa]

chosen so that the linear theory comes out exact (F_x = G a b c11 xi). The patch is cut into
strips parallel to the rolling direction; along each strip, from the leading edge x = a(y),
the traction grows with the rigid slip, dp_x = (xi/L1 - phi*y/L3) dx, dp_y = (eta/L2 +
phi*x/L3) dx, until it meets the traction bound f*p_z; there the element slides and the
traction is scaled back onto the bound along the trial direction (Kalker 1982).

Choices of this implementation (documented because FASTSIM variants differ):

- Pressure: the elliptic Hertz distribution p_z = 3Q/(2 pi a b) sqrt(1 - x^2/a^2 - y^2/b^2)
  (Kalker's original uses a parabolic one), sampled at element centres and scaled so that
  the discrete sum is exactly Q (full sliding then gives exactly mu = f).
- Friction: any :class:`~wheel_rail_adhesion.physics.friction_laws.FrictionLaw`, evaluated at the
  local sliding speed of each element, w = V*|s|, with the local slip s = L*(p_trial - p)/dx
  (the elastic spring's discrete kinematics; exact for pure longitudinal creepage, an
  approximation with L taken in the trial direction otherwise). Slip-dependent friction in
  FASTSIM goes back to Giménez, Alonso & Gómez (2005, VSD 43); the discretisation here is
  our own: each element solves w = c*(t - f(w)*p_z), c = V*L/dx, t = |p_trial|, implicitly
  by safeguarded Newton started at the upstream element's slip (see
  :func:`_sliding_friction`). Implicit because for falling friction c*p_z*|f'| often
  exceeds 1 (V = 55 m/s, 40 elements), where using the upstream slip explicitly oscillates.
- Adhesion/slip: an element leaves adhesion when |p_trial| exceeds f(0)*p_z (the static
  bound) and, once sliding, keeps sliding while a sliding solution exists (for constant
  friction: while |p_trial| > f(0+)*p_z, the kinetic bound) - the upstream state decides
  between the two admissible solutions. For static/kinetic Coulomb (Kalker & Piotrowski)
  this is "f_static in adhesion, f_kinetic in slip".
- Falling friction makes the steady problem ill-posed: the slip equation
  s = xi - L*d(f(Vs)*p_z)/dx' (x' from the leading edge) has a repelling equilibrium, so
  fine grids show stick-slip alternation along the strips and the force around the
  adhesion peak depends on the grid far more than the discretisation error. Measured
  (test_fastsim.py, the Hertz patch of R = 0.46 m on a 0.3 m rail head at Q = 65 kN,
  Polach's dry law mu0 = 0.55, A = 0.4, B = 0.6 s/m, V = 40 m/s): the peak of mu(s) is
  0.450 on 40 x 40, 0.391 on 100 x 100, 0.381 on 200 x 200 and 0.382 on 400 x 400 - 18 %
  between the default grid and a fine one - while constant friction converges (0.04 %
  from 40 x 40 to 400 x 400 at s = 0.002). Small creepage and full sliding converge too.
  The default ``friction="local"`` is therefore defined only to within that grid
  dependence near the peak; friction memory (Vollebregt & Schuttelaars 2012) would be the
  physical regularisation.
- ``friction="global"`` regularises it: one friction value per contact, taken at the
  global sliding speed w = V*|(xi, eta)| (spin not included), used as the static and the
  sliding bound - the option of evaluating friction with the rigid creepage that CONTACT
  offers (Vollebregt, CONTACT user guide; this module's reading, not checked against the
  guide). Each case then is a Coulomb problem and converges as constant friction does:
  the peak above is 0.4749 on 40 x 40 and 0.4751 on 200 and 400 x 400 (0.04 %). It is the
  falling law applied as Polach's model applies it (f at w = V*s), not the local one.

Sign convention: forces have the sign of the creepage (mu is odd in it), as in
:mod:`wheel_rail_adhesion.physics.polach`; spin phi [1/m] adds F_y = G a b sqrt(ab) c23 phi.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from wheel_rail_adhesion.physics.contact import ContactPatch
from wheel_rail_adhesion.physics.friction_laws import FrictionLaw

Array = NDArray[np.float64]

_ROOT_TOLERANCE = 1e-6
"""Relative residual |G|/(c*t) below which the local slip equation counts as solved."""
_ONSET_SPEED = 1e-9
"""Sliding speed [m/s] at which f(0+) is taken (the kinetic value of static/kinetic laws)."""
FRICTION_MODES = ("local", "global")
"""Where the friction law is evaluated: at each element's own sliding speed (``local``) or
once per contact at the global sliding speed V*|s| (``global``; see the module docstring)."""


@dataclass(frozen=True)
class TractionField:
    """FASTSIM's solution on the grid: element centres x (n_x, n_y) and y (n_y,) [m],
    element areas (n_y,) [m^2], pressure and tractions (n_x, n_y) [Pa], sliding elements
    and their sliding speed [m/s], total forces [N]. Index 0 along x is the leading edge."""

    x: Array
    y: Array
    element_area: Array
    normal_pressure: Array
    traction_x: Array
    traction_y: Array
    sliding: NDArray[np.bool_]
    sliding_speed: Array
    force_x: float
    force_y: float
    normal_load: float

    @property
    def adhesion_coefficient(self) -> float:
        """mu = F_x/Q [-]."""
        return self.force_x / self.normal_load

    @property
    def lateral_coefficient(self) -> float:
        """F_y/Q [-]."""
        return self.force_y / self.normal_load

    @property
    def adhesion_area_fraction(self) -> float:
        """Share of the contact area that sticks [-] (1 at zero creepage, 0 in full slip)."""
        area = np.broadcast_to(self.element_area, self.sliding.shape)
        return float(area[~self.sliding].sum() / area.sum())


@dataclass(frozen=True)
class _Mesh:
    y: Array  # (ny,) strip centres [m]
    dx: Array  # (ny,) element length per strip [m]
    area: Array  # (ny,) element area [m^2]
    x: Array  # (nx, ny) element centres [m]
    step: Array  # (nx, ny) distance from the previous point (leading edge for i = 0) [m]
    x_mid: Array  # (nx, ny) midpoint of that step [m]
    pressure: Array  # (nx, ny) normal pressure [Pa]


@dataclass(frozen=True)
class FastSim:
    """FASTSIM on ``contact`` with ``grid`` = (strips, elements per strip), ``iterations``
    safeguarded Newton steps per sliding element for slip-dependent friction and
    ``friction`` "local" (each element at its own sliding speed) or "global" (one value
    per contact at V*|s|: grid-independent with falling laws; module docstring).

    Strips are equally wide in y, each cut into the same number of equal elements from its
    leading edge; tractions live at element centres. Two Newton steps put the local slip
    equation within ~2e-4 of its solution in force terms except near stick/slip switches
    of falling friction (~1 %); one 40 x 40 evaluation takes ~1.4 ms with a falling law and
    ~0.3 ms with constant friction (benchmarks/bench_physics.py). Laws with array
    parameters are refused: evaluate one parameter set at a time.
    """

    contact: ContactPatch
    grid: tuple[int, int] = (40, 40)
    iterations: int = 2
    friction: str = "local"

    def __post_init__(self) -> None:
        n_strips, n_elements = self.grid
        if int(n_strips) != n_strips or int(n_elements) != n_elements or min(self.grid) < 2:
            raise ValueError(f"FASTSIM grid must be two integers >= 2, got {self.grid!r}")
        if not (int(self.iterations) == self.iterations and self.iterations >= 1):
            raise ValueError(f"iterations must be an integer >= 1, got {self.iterations!r}")
        if self.friction not in FRICTION_MODES:
            raise ValueError(
                f"friction must be one of {', '.join(FRICTION_MODES)}, got {self.friction!r}"
            )

    @property
    def flexibilities(self) -> tuple[float, float, float]:
        """L1, L2, L3 [m/Pa] (Kalker 1982): longitudinal, lateral, spin."""
        c, a, b = self.contact, self.contact.semi_axis_a, self.contact.semi_axis_b
        g = c.shear_modulus
        return (
            8.0 * a / (3.0 * c.c11 * g),
            8.0 * a / (3.0 * c.c22 * g),
            np.pi * a * np.sqrt(a / b) / (4.0 * c.c23 * g),
        )

    @cached_property
    def _mesh(self) -> _Mesh:
        c = self.contact
        a, b = c.semi_axis_a, c.semi_axis_b
        n_strips, n_elements = (int(n) for n in self.grid)
        y = b * (-1.0 + (2.0 * np.arange(n_strips) + 1.0) / n_strips)
        half_length = a * np.sqrt(1.0 - (y / b) ** 2)
        dx = 2.0 * half_length / n_elements
        dy = 2.0 * b / n_strips
        i = np.arange(n_elements)[:, None]
        x = half_length - (i + 0.5) * dx
        step = np.where(i == 0, 0.5, 1.0) * dx
        pressure = np.sqrt(np.maximum(1.0 - (x / a) ** 2 - (y / b) ** 2, 0.0))
        pressure *= c.normal_load / np.sum(pressure * dx * dy)  # discrete sum = Q exactly
        return _Mesh(
            y=y, dx=dx, area=dx * dy, x=x, step=step, x_mid=x + 0.5 * step, pressure=pressure
        )

    # -- public API ---------------------------------------------------------------------
    def adhesion(self, creepage: ArrayLike, vehicle_speed: ArrayLike, law: FrictionLaw) -> Array:
        """Adhesion coefficient mu = F_x/Q [-] for longitudinal creepage s [-] at vehicle speed
        V [m/s]; both broadcast, all cases march together (vectorised over cases x strips)."""
        s, v = np.broadcast_arrays(np.asarray(creepage, float), np.asarray(vehicle_speed, float))
        zeros = np.zeros(s.size)
        tx, _, _, _ = self._march(s.ravel(), zeros, zeros, v.ravel(), law)
        force = np.einsum("imj,j->m", tx, self._mesh.area)
        return (force / self.contact.normal_load).reshape(s.shape)

    def traction(
        self,
        creepage: float,
        vehicle_speed: float,
        law: FrictionLaw,
        *,
        lateral_creepage: float = 0.0,
        spin: float = 0.0,
    ) -> TractionField:
        """The traction distribution for creepages xi (longitudinal), eta (lateral) [-],
        spin phi [1/m] at vehicle speed V [m/s]: for plots and the adhesion-area fraction."""
        tx, ty, sliding, speed = self._march(
            np.array([creepage], float),
            np.array([lateral_creepage], float),
            np.array([spin], float),
            np.array([vehicle_speed], float),
            law,
        )
        m = self._mesh
        return TractionField(
            x=m.x,
            y=m.y,
            element_area=m.area,
            normal_pressure=m.pressure,
            traction_x=tx[:, 0],
            traction_y=ty[:, 0],
            sliding=sliding[:, 0],
            sliding_speed=speed[:, 0],
            force_x=float(np.sum(tx[:, 0] * m.area)),
            force_y=float(np.sum(ty[:, 0] * m.area)),
            normal_load=self.contact.normal_load,
        )

    # -- the march along the rolling direction ------------------------------------------
    def _march(
        self, xi: Array, eta: Array, phi: Array, speed: Array, law: FrictionLaw
    ) -> tuple[Array, Array, NDArray[np.bool_], Array]:
        """Tractions (nx, M, ny) [Pa], sliding flags and sliding speeds [m/s] for M cases,
        marching all strips of all cases together from the leading edge (Kalker 1982)."""
        if np.ndim(law.vector()) > 1:
            raise ValueError(
                "FastSim evaluates one friction parameter set at a time; loop over the sets"
            )
        if np.any(speed < 0.0) or not np.all(np.isfinite(speed)):
            raise ValueError("vehicle speed must be finite and >= 0 [m/s]")
        m, (l1, l2, l3) = self._mesh, self.flexibilities
        v = speed[:, None]
        pressure = m.pressure[:, None, :]  # (nx, 1, ny)
        if self.friction == "global":  # one value per case: f at w = V*|(xi, eta)|
            f_onset = np.asarray(law.value(v * np.hypot(xi, eta)[:, None], v), dtype=float)
            static_bound = f_onset * pressure
            constant = True
        else:
            static_bound = law.value(0.0, v) * pressure  # leaving adhesion: f(0) p_z
            f_onset = np.broadcast_to(law.value(_ONSET_SPEED, v), v.shape)
            constant = _constant_in_slip(law, v)
        two_d = bool(np.any(eta) or np.any(phi))
        # rigid-slip increments of the trial traction per step [Pa] (Kalker 1982)
        inc_x = (xi[:, None] / l1 - phi[:, None] * m.y / l3) * m.step[:, None, :]
        inc_y = (eta[:, None] / l2 + phi[:, None] * m.x_mid[:, None, :] / l3) * m.step[:, None, :]
        c_x = v * l1 / m.dx  # converts released traction to sliding speed [m/s/Pa]
        shape = inc_x.shape
        tx, ty, speeds = np.zeros(shape), np.zeros(shape), np.zeros(shape)
        sliding = np.zeros(shape, dtype=bool)
        px, py, w = np.zeros(shape[1:]), np.zeros(shape[1:]), np.zeros(shape[1:])
        slide = np.zeros(shape[1:], dtype=bool)
        with np.errstate(divide="ignore", invalid="ignore"):  # masked by np.where
            for i in range(shape[0]):
                ptx = px + inc_x[i]
                if two_d:
                    pty = py + inc_y[i]
                    t = np.hypot(ptx, pty)
                    c = v * np.hypot(l1 * ptx, l2 * pty) / (t * m.dx)
                else:
                    t, c = np.abs(ptx), c_x
                pz = pressure[i]
                if constant:
                    f, keeps_sliding = f_onset, t > f_onset * pz
                else:
                    f, w, keeps_sliding = _sliding_friction(law, v, t, pz, c, w, self.iterations)
                slide = (t > static_bound[i]) | (slide & keeps_sliding)
                bound = f * pz
                scale = np.where(slide, bound / t, 1.0)
                px = tx[i] = ptx * scale
                w = speeds[i] = np.where(slide, c * (t - bound), 0.0)
                sliding[i] = slide
                if two_d:
                    py = ty[i] = pty * scale
        return tx, ty, sliding, speeds


def _constant_in_slip(law: FrictionLaw, vehicle_speed: Array) -> bool:
    """True when f does not vary with the sliding speed (Coulomb, static/kinetic Coulomb),
    probed over 1e-6...1e3 m/s: then FASTSIM needs no local iteration."""
    probe = np.logspace(-6.0, 3.0, 28)
    return bool(np.all(law.derivative(probe, vehicle_speed) == 0.0))


def _sliding_friction(
    law: FrictionLaw,
    v: Array,
    t: Array,
    pz: Array,
    c: Array,
    w_upstream: Array,
    iterations: int,
) -> tuple[Array, Array, NDArray[np.bool_]]:
    """Friction f, sliding speed w [m/s] and whether a sliding solution exists, for the
    element equation G(w) = w - c*(t - f(w)*p_z) = 0 on [0, c*t].

    Newton from the upstream element's slip (if it slides); at the onset of sliding and
    where G' <= 0 (left of G's minimum) it starts from w_r = c*(t - f(c*t)*p_z), an upper
    bound of the root for decreasing f, with G(w_r) >= 0. For convex f (all falling laws
    here but Savkoor and Kraft/Fingberg) G is convex, so from there the iterates approach
    the stable (largest) root from the right; a sliding solution exists iff G reaches ~0.
    Values for sticking elements are unused by the caller.
    """
    # The private evaluators skip the public wrappers' argument normalisation (hot path):
    # w >= 0 and the vehicle speed v is an array here.
    hi = c * t
    c_pz = c * pz
    restart = np.maximum(hi - c_pz * law._value(hi, v), 0.0)
    w = np.where(w_upstream > 0.0, np.minimum(w_upstream, hi), restart)
    for _ in range(iterations):
        residual = w - hi + c_pz * law._value(w, v)
        slope = 1.0 + c_pz * law._derivative(w, v)
        w = np.clip(np.where(slope > 0.0, w - residual / slope, restart), 0.0, hi)
    f = law._value(w, v)
    found = w - hi + c_pz * f <= _ROOT_TOLERANCE * hi
    return f, w, found
