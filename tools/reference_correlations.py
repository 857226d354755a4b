"""Reference values of the validation scenes, computed from published correlations and
independent of rust-dem:

- `terminal_velocity`: the terminal velocity of a lone sphere with the Dallavalle drag
  coefficient C_d = (0.63 + 4.8 / sqrt(Re))^2, which is Di Felice's (1994) drag at eps = 1,
  from the force balance (rho_p - rho_f) g pi d^3 / 6 = 1/2 C_d rho_f (pi d^2 / 4) v^2, solved
  by bisection;
- `ergun_pressure_gradient`: Ergun's (1952, Chem. Eng. Prog. 48, 89) fixed-bed pressure
  gradient, Pa/m.

    import sys; sys.path.insert(0, "tools")
    from reference_correlations import terminal_velocity, ergun_pressure_gradient

SI units throughout.
"""

import math


def dallavalle_drag_coefficient(reynolds):
    """C_d of a sphere at particle Reynolds number `reynolds` (> 0), Dallavalle (1948)."""
    return (0.63 + 4.8 / math.sqrt(reynolds)) ** 2


def terminal_velocity(particle_density, fluid_density, viscosity, diameter, gravity=9.81):
    """Terminal settling speed (m/s) of a sphere with the Dallavalle C_d, by bisection.

    particle_density, fluid_density in kg/m^3 (particle heavier), viscosity the dynamic mu in
    Pa s, diameter in m, gravity in m/s^2.
    """
    if particle_density <= fluid_density:
        raise ValueError("terminal_velocity: the particle must be heavier than the fluid")

    def residual(speed):
        reynolds = fluid_density * diameter * speed / viscosity
        drag = 0.5 * dallavalle_drag_coefficient(reynolds) * fluid_density * math.pi * diameter**2 / 4 * speed**2
        return (particle_density - fluid_density) * gravity * math.pi * diameter**3 / 6 - drag

    low, high = 1e-12, 1e3
    for _ in range(200):
        middle = 0.5 * (low + high)
        if residual(middle) > 0:
            low = middle
        else:
            high = middle
    return 0.5 * (low + high)


def ergun_pressure_gradient(void_fraction, superficial_velocity, diameter, viscosity, fluid_density):
    """Ergun's pressure gradient (Pa/m) through a fixed bed of spheres:
    150 mu (1-eps)^2 U / (eps^3 d^2) + 1.75 rho (1-eps) U^2 / (eps^3 d)."""
    eps, u = void_fraction, superficial_velocity
    return (150 * viscosity * (1 - eps) ** 2 * u / (eps**3 * diameter**2)
            + 1.75 * fluid_density * (1 - eps) * u**2 / (eps**3 * diameter))
