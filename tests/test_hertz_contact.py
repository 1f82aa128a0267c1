"""The linearised Hertz contact spring against closed forms and the paper's value."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import ellipe, ellipkm1

import railvib as rv

P_SINGLE_AXLE = 205.8e3   # paper 5.1: axle load [N]
R_SINGLE_AXLE = 0.42      # paper 5.1: wheel radius [m]


def test_circular_contact_is_the_hertz_sphere():
    # Wheel radius = rail-head radius: A = B = 1/(2R), a circle with a^3 = 3 P R / (4 E*) and
    # delta = a^2 / R, R the relative radius of curvature (= R here). Rounding only.
    c = rv.HertzContact(0.3, rail_head_radius=0.3)
    P = 5e4
    a = (3 * P * 0.3 / (4 * c.contact_modulus)) ** (1 / 3)
    assert c.compression(P) == pytest.approx(a * a / 0.3, rel=1e-14)
    assert c.wheel_stiffness(P) == pytest.approx(1.5 * P / (a * a / 0.3), rel=1e-14)
    assert c.contact_modulus == pytest.approx(2.1e11 / (2 * (1 - 0.09)), rel=1e-15)


def test_near_circular_contact_is_continuous():
    # The ellipse solution joins the circle: a curvature ratio 1 + 1e-6 moves delta by O(1e-6).
    P = 5e4
    circle = rv.HertzContact(0.3, rail_head_radius=0.3).compression(P)
    nearly = rv.HertzContact(0.3, rail_head_radius=0.3 / (1 + 1e-6)).compression(P)
    assert nearly == pytest.approx(circle, rel=2e-6)


@pytest.mark.parametrize("rail_head_radius", [0.3, 0.2, 0.08, 0.013, 1e3])
def test_ellipse_satisfies_johnson_eq_3_64(rail_head_radius):
    # Check the solution against all three relations of Johnson (1985) Eq. 3.64 evaluated with
    # scipy's elliptic integrals (an independent implementation of K and E; ellipkm1 takes
    # 1 - e^2 = (b/a)^2 directly): only the curvature ratio and the first relation were used
    # to solve, so the second and the approach are independent checks. 1e-10: the bisection
    # stops at 1e-15 in log (b/a)^2 and the relations amplify it by their condition (~1e3
    # for the most elongated case, a/b ~ 400).
    c = rv.HertzContact(0.42, rail_head_radius=rail_head_radius)
    P = 1e5
    a, b = (float(x) for x in c.semi_axes(P))
    q = (b / a) ** 2
    K, E = ellipkm1(q), ellipe(1 - q)
    e2 = 1 - q
    p0 = 3 * P / (2 * math.pi * a * b)
    scale = p0 / c.contact_modulus * b / (e2 * a * a)
    small, large = sorted(c.relative_curvatures)
    assert scale * (K - E) == pytest.approx(small, rel=1e-10)
    assert scale * (E / q - K) == pytest.approx(large, rel=1e-10)
    assert c.compression(P) == pytest.approx(p0 / c.contact_modulus * b * K, rel=1e-10)
    assert a >= b


def test_stiffness_grows_as_the_cube_root_of_the_load():
    # delta ~ P^(2/3), so k_H = 3P/(2 delta) ~ P^(1/3): eight times the load, twice the stiffness.
    c = rv.HertzContact(0.42)
    assert c.wheel_stiffness(8e4) == pytest.approx(2 * c.wheel_stiffness(1e4), rel=1e-13)
    assert c.wheelset_stiffness(2e5) == pytest.approx(2 * c.wheel_stiffness(1e5), rel=1e-15)


def test_single_axle_value_of_the_paper():
    # Paper 5.1: "the Hertz contact stiffness is estimated as 2.7e9 N/m (for two wheels)",
    # wheel radius 0.42 m, axle load 205.8 kN (102.9 kN per wheel). The paper names neither
    # the rail profile nor E and nu. With the defaults (UIC 60 head, crown radius 0.3 m;
    # E = 2.1e11 Pa, nu = 0.3): 1.431e9 N/m per wheel, 2.862e9 per wheelset, 6.0 % above
    # 2.7e9. k_H ~ (E*^2 R_e P)^(1/3) depends weakly on the head radius: over 0.2-0.3 m (worn
    # or older BS heads to a new UIC 60) it runs 1.346e9-1.431e9 per wheel, a range that
    # contains the paper's 1.35e9. So: 7 % for the default (the 6 % spread plus the paper's
    # two significant figures), and the paper's value inside the 0.2-0.3 m range.
    default = rv.HertzContact(R_SINGLE_AXLE)
    per_wheel = float(default.wheel_stiffness(P_SINGLE_AXLE / 2))
    assert per_wheel == pytest.approx(1.431e9, rel=1e-3)
    assert float(default.wheelset_stiffness(P_SINGLE_AXLE)) == pytest.approx(2.7e9, rel=0.07)
    bracket = [float(rv.HertzContact(R_SINGLE_AXLE, rail_head_radius=r).wheel_stiffness(P_SINGLE_AXLE / 2))
               for r in (0.2, 0.3)]
    assert bracket[0] < 1.35e9 < bracket[1]


def test_mk3_value():
    # Table 5: wheel diameter 0.914 m; static axle load (21400/4 + 2707/2 + 1375) x 9.81 N =
    # 79.25 kN. With the defaults: 2.114e9 N/m per wheelset (1.057e9 per wheel).
    mk3 = rv.presets.vehicle("mk3")
    k = mk3.contact_stiffness
    assert np.allclose(k, 2.1139e9, rtol=1e-4)
    assert np.array_equal(k, rv.HertzContact(0.457).wheelset_stiffness(np.full(4, 8078.5 * 9.81)))


def test_bad_input():
    with pytest.raises(ValueError, match="wheel_radius"):
        rv.HertzContact(0.0)
    with pytest.raises(ValueError, match="rail_head_radius"):
        rv.HertzContact(0.42, rail_head_radius=math.inf)
    with pytest.raises(ValueError, match="wheel_profile_radius"):
        rv.HertzContact(0.42, wheel_profile_radius=-0.5)
    with pytest.raises(ValueError, match="poisson_ratio"):
        rv.HertzContact(0.42, poisson_ratio=0.5)
    with pytest.raises(ValueError, match="wheel_load"):
        rv.HertzContact(0.42).wheel_stiffness(0.0)
    with pytest.raises(ValueError, match="axle_load"):
        rv.HertzContact(0.42).wheelset_stiffness([1e5, -1.0])
