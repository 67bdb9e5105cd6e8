"""The review's case study: the findings it reports, reproduced from the fitted laws."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from wheel_rail_adhesion.physics.contact import ContactPatch, hertz_contact
from wheel_rail_adhesion.physics.polach import PolachModel
from wheel_rail_adhesion.physics.review_case import (
    CASES,
    COLUMNS,
    WHEEL_LOAD,
    case_contact,
    case_curves,
    case_model,
    law_crossing_creepage,
    write_case_study,
)


def test_wheel_load_is_half_of_13_tonnes_and_contact_is_hertz() -> None:
    assert pytest.approx(13e3 * 9.81 / 2.0) == WHEEL_LOAD
    c = case_contact()
    assert c.normal_load == WHEEL_LOAD
    # the notes' roller check (65 kN: a = 4.5 mm, b = 5.2 mm), scaled by (Q/65 kN)^(1/3)
    scale = (WHEEL_LOAD / 65e3) ** (1.0 / 3.0)
    assert c.semi_axis_a == pytest.approx(4.5e-3 * scale, rel=0.05)
    assert c.semi_axis_b == pytest.approx(5.2e-3 * scale, rel=0.05)


@pytest.mark.parametrize("case", sorted(CASES))
def test_coulomb_curve_saturates_and_stays_flat(case: str) -> None:
    s, curves = case_curves(case)
    f = CASES[case].laws["coulomb"].value(0.0)
    mu = curves["coulomb"]
    assert np.all(np.diff(mu) >= 0.0) and np.all(mu <= f)
    beyond = mu[s >= 0.05]
    assert np.ptp(beyond) < 1e-4 * f and beyond[0] > 0.9999 * f


@pytest.mark.parametrize("case", sorted(CASES))
def test_linear_coulomb_falls_linearly_then_stays_at_its_floor(case: str) -> None:
    c = CASES[case]
    law = c.laws["linear"]
    s_c = float(law.characteristic_speed) / c.vehicle_speed  # characteristic creepage
    s, curves = case_curves(case)
    mu = curves["linear"]
    floor = mu[s >= s_c + 1e-3]
    assert np.ptp(floor) < 1e-4 * law.c and floor.mean() == pytest.approx(law.c, rel=1e-4)
    # saturated and still falling: mu follows a - b*s*V
    falling = (s >= 0.03) & (s <= s_c - 5e-3)
    slope, intercept = np.polyfit(s[falling], mu[falling], 1)
    assert slope == pytest.approx(-law.b * c.vehicle_speed, rel=0.01)
    assert intercept == pytest.approx(law.a, rel=0.01)
    residual = mu[falling] - (slope * s[falling] + intercept)
    assert np.max(np.abs(residual)) < 1e-3 * law.a


def test_at_200_kmh_rational_above_exponential_below_the_crossing_and_below_beyond() -> None:
    crossing = law_crossing_creepage("review-200")
    assert crossing is not None and 0.10 < crossing < 0.14
    s, curves = case_curves("review-200")
    gap = curves["rational"] - curves["exponential"]
    assert np.all(gap[(s >= 0.005) & (s <= crossing - 2e-3)] > 0.0)
    assert np.all(gap[s >= crossing + 2e-3] < 0.0)
    # the exponential curve flattens out onto its asymptote c = 0.1
    exponential = curves["exponential"]
    assert exponential[-1] - 0.1 < 1e-3
    slope = np.gradient(exponential, s)
    assert abs(slope[-1]) < 0.02 * abs(slope[s >= 0.05][0])


def test_at_190_kmh_the_fitted_rational_law_stays_below_the_exponential_one() -> None:
    assert law_crossing_creepage("review-190") is None
    s, curves = case_curves("review-190")
    assert np.all(curves["rational"][s >= 0.01] < curves["exponential"][s >= 0.01])


def test_crossing_does_not_depend_on_the_assumed_contact() -> None:
    crossing = law_crossing_creepage("review-200")
    s = np.linspace(0.05, 0.2, 15001)
    for contact in (
        case_contact(),
        hertz_contact(wheel_radius=0.46, rail_radius=0.3, normal_load=WHEEL_LOAD),
        ContactPatch(0.003, 0.009, WHEEL_LOAD),
    ):
        _, curves = case_curves("review-200", s, PolachModel(contact, 1.0, 1.0))
        gap = curves["rational"] - curves["exponential"]
        i = np.nonzero(np.diff(np.sign(gap)))[0]
        assert i.size == 1 and s[i[0]] <= crossing <= s[i[0] + 1]


def test_curves_depend_on_the_contact_only_through_the_stiffness_ratio() -> None:
    c = case_contact()
    twin = ContactPatch(
        c.semi_axis_a,
        c.semi_axis_b,
        3.0 * c.normal_load,
        shear_modulus=3.0 * c.shear_modulus,
        poisson_ratio=c.poisson_ratio,
    )
    assert case_model(twin).stiffness_ratio == pytest.approx(case_model(c).stiffness_ratio)
    _, ours = case_curves("review-200", model=case_model(c))
    _, theirs = case_curves("review-200", model=case_model(twin))
    for name in COLUMNS[1:]:
        assert theirs[name] == pytest.approx(ours[name], rel=1e-13)


@pytest.mark.parametrize("case", sorted(CASES))
def test_write_case_study_writes_csv_and_png(case: str, tmp_path) -> None:
    out = tmp_path / "nested" / case
    written = write_case_study(case, out)
    assert written["csv"] == out / "curves.csv" and written["png"] == out / "curves.png"
    with (out / "curves.csv").open() as stream:
        rows = list(csv.reader(stream))
    assert tuple(rows[0]) == COLUMNS == ("creepage", "coulomb", "linear", "rational", "exponential")
    data = np.array(rows[1:], dtype=float)
    s, curves = case_curves(case)
    assert data[:, 0] == pytest.approx(s)
    assert data[0, 0] == 0.0 and data[-1, 0] == pytest.approx(0.4)
    for j, name in enumerate(COLUMNS[1:], start=1):
        assert data[:, j] == pytest.approx(curves[name], rel=1e-7, abs=1e-12)
    assert (out / "curves.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_unknown_case_lists_the_known_ones(tmp_path) -> None:
    with pytest.raises(ValueError, match="review-190, review-200"):
        write_case_study("review-210", tmp_path)
