"""tools/reference_correlations.py against the limits the formulas have in closed form.

- Terminal velocity, viscous limit: at Re -> 0 the Dallavalle C_d tends to 4.8^2 / Re =
  23.04 / Re, so v = (rho_p - rho_f) g d^2 / (18 mu) x 24 / 23.04 (Stokes' law scaled).
- Terminal velocity, inertial limit: at Re -> oo C_d tends to 0.63^2, so
  v = sqrt(4 (rho_p - rho_f) g d / (3 0.63^2 rho_f)).
- The force balance itself holds at the returned speed for a 2 mm glass bead in water.
- Ergun (1952): at a vanishing velocity the gradient is the Blake-Kozeny term alone, and it
  is linear plus quadratic in U (the published coefficients 150 and 1.75).
"""

import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tools"))
from reference_correlations import (  # noqa: E402
    dallavalle_drag_coefficient,
    ergun_pressure_gradient,
    terminal_velocity,
)


def test_viscous_limit():
    d, rho_p, rho_f, mu, g = 1e-6, 2500.0, 1000.0, 1e-3, 9.81
    stokes = (rho_p - rho_f) * g * d**2 / (18 * mu)
    assert abs(terminal_velocity(rho_p, rho_f, mu, d, g) / (stokes * 24 / 23.04) - 1) < 1e-3


def test_inertial_limit():
    d, rho_p, rho_f, mu, g = 1.0, 7800.0, 1.2, 1e-9, 9.81
    newton = math.sqrt(4 * (rho_p - rho_f) * g * d / (3 * 0.63**2 * rho_f))
    assert abs(terminal_velocity(rho_p, rho_f, mu, d, g) / newton - 1) < 1e-3


def test_force_balance_of_a_glass_bead_in_water():
    d, rho_p, rho_f, mu, g = 2e-3, 2500.0, 1000.0, 1e-3, 9.81
    v = terminal_velocity(rho_p, rho_f, mu, d, g)
    weight = (rho_p - rho_f) * g * math.pi * d**3 / 6
    drag = 0.5 * dallavalle_drag_coefficient(rho_f * d * v / mu) * rho_f * math.pi * d**2 / 4 * v**2
    assert abs(drag / weight - 1) < 1e-9
    # a 2 mm glass bead settles at some 0.2 - 0.3 m/s in water (Re of several hundred)
    assert 0.2 < v < 0.3, v


def test_ergun_terms():
    eps, d, mu, rho = 0.4, 1e-3, 1.8e-5, 1.2
    blake_kozeny = 150 * mu * (1 - eps) ** 2 / (eps**3 * d**2)
    assert abs(ergun_pressure_gradient(eps, 1e-9, d, mu, rho) / (blake_kozeny * 1e-9) - 1) < 1e-6
    burke_plummer = 1.75 * rho * (1 - eps) / (eps**3 * d)
    u = 0.5
    assert abs(ergun_pressure_gradient(eps, u, d, mu, rho) - (blake_kozeny * u + burke_plummer * u**2)) < 1e-9
