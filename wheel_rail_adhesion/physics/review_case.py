"""The 2023 review's case study: four fitted friction laws in Polach's model.

Full-scale roller rig, wet rail, axle load 13 t (Q = 13e3 kg * 9.81 m/s^2 / 2 per wheel).
The review fitted four laws, from the static value, the asymptote and one point of the
measured curve, at 190 and 200 km/h, and put them into Polach's model with k_A = k_S = 1
(the review's case study), with w = s*V [m/s]:

    190 km/h: f_C = 0.19;  f_L = max(0.19 - 0.005 w, 0.16);  f_R = 0.19/(1 + 0.03 w);
              f_E = 0.1 + 0.09 exp(-0.06 w)
    200 km/h: f_C = 0.2;   f_L = max(0.2 - 0.02 w, 0.1);     f_R = 0.2/(1 + 0.1 w);
              f_E = 0.1 + 0.1 exp(-0.25 w)

In the registry: ``coulomb(c)``, ``linear_coulomb(a, b, c)``, ``bochet(f_s, k)`` (the
rational law c + b/(a + w) with c = 0, a = 1/k, b = f_s/k) and ``exponential(a, b, c)``.

The review does not state the contact; we assume the wheel/roller geometry below and get
the semi-axes from :func:`~wheel_rail_adhesion.physics.contact.hertz_contact`. Polach's curve
depends on the contact only through the stiffness ratio pi*G*a*b*c11/(4Q), and at a given
creepage mu grows with f, so where two curves cross is where their friction laws cross:
the contact assumption moves the initial slope, not the crossing.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import NDArray
from scipy.optimize import brentq

from wheel_rail_adhesion.errors import UsageError
from wheel_rail_adhesion.physics.contact import ContactPatch, hertz_contact
from wheel_rail_adhesion.physics.friction_laws import FrictionLaw, make_friction_law
from wheel_rail_adhesion.physics.polach import PolachModel

Array = NDArray[np.float64]

AXLE_LOAD_KG = 13e3
"""Axle load of the review's roller-rig tests [kg]."""
GRAVITY = 9.81
"""Gravitational acceleration [m/s^2]."""
WHEEL_LOAD = AXLE_LOAD_KG * GRAVITY / 2.0
"""Normal load Q per wheel [N] (63.8 kN)."""
WHEEL_RADIUS = 0.46
"""Assumed wheel rolling radius [m] (conical tread: no transverse curvature)."""
ROLLER_RADIUS = 0.5
"""Assumed roller rolling radius [m]."""
ROLLER_HEAD_RADIUS = 0.3
"""Assumed transverse radius of the roller's rail-shaped head [m]."""
K_A = 1.0
"""Polach's reduction factor in the adhesion area [-], as in the review."""
K_S = 1.0
"""Polach's reduction factor in the slip area [-], as in the review."""
CREEPAGE_MAX = 0.4
"""Upper end of the written creep curves [-]."""
CREEPAGE_POINTS = 401
"""Points of the written creep curves, 0 ... CREEPAGE_MAX in steps of 0.001."""
COLUMNS = ("creepage", "coulomb", "linear", "rational", "exponential")
"""Columns of ``curves.csv``."""


@dataclass(frozen=True)
class Case:
    """One speed of the case study: V [km/h] and the four fitted laws, by column name."""

    name: str
    speed_kmh: float
    laws: dict[str, FrictionLaw]

    @property
    def vehicle_speed(self) -> float:
        """V [m/s]."""
        return self.speed_kmh / 3.6


CASES: dict[str, Case] = {
    "review-190": Case(
        "review-190",
        190.0,
        {
            "coulomb": make_friction_law("coulomb", c=0.19),
            "linear": make_friction_law("linear_coulomb", a=0.19, b=0.005, c=0.16),
            "rational": make_friction_law("bochet", f_s=0.19, k=0.03),
            "exponential": make_friction_law("exponential", a=0.09, b=0.06, c=0.1),
        },
    ),
    "review-200": Case(
        "review-200",
        200.0,
        {
            "coulomb": make_friction_law("coulomb", c=0.2),
            "linear": make_friction_law("linear_coulomb", a=0.2, b=0.02, c=0.1),
            "rational": make_friction_law("bochet", f_s=0.2, k=0.1),
            "exponential": make_friction_law("exponential", a=0.1, b=0.25, c=0.1),
        },
    ),
}
"""The review's two fitted cases."""


def get_case(case: str) -> Case:
    """The case called ``case``; ValueError naming the known ones otherwise."""
    try:
        return CASES[case]
    except KeyError:
        raise UsageError(f"unknown case {case!r}; known cases: {', '.join(CASES)}") from None


def case_contact() -> ContactPatch:
    """The assumed contact: Hertz for the wheel on the roller at the wheel load."""
    return hertz_contact(
        wheel_radius=WHEEL_RADIUS,
        rail_radius=ROLLER_HEAD_RADIUS,
        roller_radius=ROLLER_RADIUS,
        normal_load=WHEEL_LOAD,
    )


def case_model(contact: ContactPatch | None = None) -> PolachModel:
    """Polach's model with the review's k_A = k_S = 1 on ``contact`` (default: assumed)."""
    return PolachModel(contact or case_contact(), K_A, K_S)


def case_curves(
    case: str, creepage: Array | None = None, model: PolachModel | None = None
) -> tuple[Array, dict[str, Array]]:
    """Creepage [-] and mu [-] of the four laws, by column name."""
    c = get_case(case)
    s = np.linspace(0.0, CREEPAGE_MAX, CREEPAGE_POINTS) if creepage is None else creepage
    m = model or case_model()
    return s, {name: m.adhesion(s, c.vehicle_speed, law) for name, law in c.laws.items()}


def law_crossing_creepage(
    case: str,
    first: str = "rational",
    second: str = "exponential",
    creepage_max: float = CREEPAGE_MAX,
) -> float | None:
    """Creepage s [-] in (0, creepage_max] where f_first(sV) = f_second(sV), or None: where
    the two Polach curves cross, whatever the contact (mu rises with f at fixed s)."""
    c = get_case(case)
    la, lb, v = c.laws[first], c.laws[second], c.vehicle_speed

    def gap(s: float) -> float:
        return float(la.value(s * v) - lb.value(s * v))

    grid = np.linspace(creepage_max / 400.0, creepage_max, 400)
    signs = np.sign([gap(s) for s in grid])
    change = np.nonzero(signs[:-1] * signs[1:] < 0)[0]
    if change.size == 0:
        return None
    return float(brentq(gap, grid[change[0]], grid[change[0] + 1], xtol=1e-12))


def contact_summary(contact: ContactPatch) -> str:
    """The assumed contact parameters as plot text."""
    model = case_model(contact)
    return (
        f"wheel R = {WHEEL_RADIUS} m on roller R = {ROLLER_RADIUS} m, head radius "
        f"{ROLLER_HEAD_RADIUS} m (Hertz)\n"
        f"Q = {contact.normal_load / 1e3:.1f} kN, a = {contact.semi_axis_a * 1e3:.2f} mm, "
        f"b = {contact.semi_axis_b * 1e3:.2f} mm, G = {contact.shear_modulus / 1e9:.1f} GPa, "
        f"c11 = {contact.c11:.2f}\n"
        f"k_A = k_S = {K_A:g}, stiffness ratio pi G a b c11/(4Q) = "
        f"{model.stiffness_ratio:.1f}"
    )


def write_case_study(case: str, out_dir: Path) -> dict[str, Any]:
    """Write ``curves.csv`` (columns creepage,coulomb,linear,rational,exponential) and
    ``curves.png`` for ``case`` into ``out_dir`` (created); return what was written."""
    c = get_case(case)
    contact = case_contact()
    s, curves = case_curves(case, model=case_model(contact))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv_path, png_path = out / "curves.csv", out / "curves.png"
    _write_csv(csv_path, s, curves)
    crossing = law_crossing_creepage(case)
    _plot(png_path, c, s, curves, contact, crossing)
    return {
        "case": c.name,
        "vehicle_speed": c.vehicle_speed,
        "csv": csv_path,
        "png": png_path,
        "semi_axis_a": contact.semi_axis_a,
        "semi_axis_b": contact.semi_axis_b,
        "crossing_creepage": crossing,
    }


def _write_csv(path: Path, creepage: Array, curves: dict[str, Array]) -> None:
    with path.open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(COLUMNS)
        for i, s in enumerate(creepage):
            writer.writerow([f"{s:.6g}"] + [f"{curves[name][i]:.8g}" for name in COLUMNS[1:]])


def _plot(
    path: Path,
    case: Case,
    creepage: Array,
    curves: dict[str, Array],
    contact: ContactPatch,
    crossing: float | None,
) -> None:
    figure = Figure(figsize=(8.0, 5.5), dpi=120)
    FigureCanvasAgg(figure)
    ax = figure.add_subplot()
    labels = {
        "coulomb": "Coulomb",
        "linear": "linear + Coulomb",
        "rational": "rational (Bochet form)",
        "exponential": "exponential",
    }
    for name in COLUMNS[1:]:
        ax.plot(creepage * 100.0, curves[name], label=labels[name])
    if crossing is not None:
        ax.axvline(
            crossing * 100.0,
            color="0.6",
            linestyle=":",
            label=f"rational = exponential at s = {crossing * 100:.1f} %",
        )
    ax.set_xlabel("creepage s [%]")
    ax.set_ylabel("adhesion coefficient mu = F_x/Q [-]")
    ax.set_title(
        f"Review case study, wet roller rig, 13 t axle load, {case.speed_kmh:g} km/h\n"
        "Polach's model with four fitted friction laws"
    )
    ax.set_xlim(0.0, creepage[-1] * 100.0)
    ax.set_ylim(0.0, None)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    ax.text(
        0.03,
        0.04,
        "assumed contact:\n" + contact_summary(contact),
        transform=ax.transAxes,
        ha="left",
        va="bottom",
        fontsize=7,
        bbox={"boxstyle": "round", "fc": "white", "alpha": 0.8},
    )
    figure.tight_layout()
    figure.savefig(path)
