"""Unsteady attached-flow aerodynamics of a section: indicial state-space form.

The circulatory lift lags the normal velocity at the three-quarter chord through
two aerodynamic states, the state-space form of the indicial (Wagner) response
(Leishman & Nguyen, "State-space representation of unsteady airfoil behavior",
AIAA J. 28(5), 1990). The indicial function is R. T. Jones's two-pole fit of
Wagner's function (Jones, NACA Report 681, 1940)::

    phi(s) = 1 - A1 exp(-b1 s) - A2 exp(-b2 s),  A1 = 0.165, b1 = 0.0455,
                                                  A2 = 0.335, b2 = 0.3,

with s the distance travelled in semi-chords. Compressibility follows
Prandtl-Glauert similarity: the lift-curve slope is the table's a_0(M) and the
exponents are scaled by beta^2 = 1 - M^2 (Leishman, J. Aircraft 25(10), 1988,
"Validation of approximate indicial aerodynamic functions for two-dimensional
subsonic flow"). Written on the normal velocity ``w`` rather than the angle, the
equations hold for a time-varying free stream V(t) (the time constants follow
b / V(t), the circulation follows V w; van der Wall & Leishman, J. Am. Helicopter
Soc. 39(4), 1994)::

    dx_i/dt = beta^2 b_i (V / b) (A_i w - x_i),      i = 1, 2
    w_E     = (1 - A1 - A2) w + x1 + x2

The effective angle is ``alpha_E = alpha_q + (w_E - w) cos(alpha_q) / V``, where
``alpha_q = alpha + (b q / V)(1 + cos alpha)/2`` is the quasi-steady angle at the
three-quarter chord (pitch rate q about the quarter chord; the factor moves the
reference from the 3/4 chord in forward flow to the geometric 1/4 chord, which is
the aerodynamic 3/4 chord in reverse flow). In forward flow at small angles this
is Theodorsen's theory with C(k) replaced by the two-pole approximation, whose
error is at most 1.7 % in |C| and 1.3 deg in phase for k = 0.05..0.5.

Non-circulatory (apparent-mass) lift and moment about the quarter chord are the
quasi-steady Theodorsen terms, in the ONERA notation of Petot (La Recherche
Aerospatiale 1989-5, "Differential equation modeling of dynamic stall") and Tran &
Petot (Vertica 5, 1981)::

    C_L,nc = s alpha' + k theta'',   C_M,nc = s_m (alpha' + theta') + k_m theta''

(' = d/dtau, tau = V t / b) with s = pi, k = pi/2, s_m = -pi/4, k_m = -3 pi/16 in
incompressible flow and the Mach dependence of s and k used with the ONERA model:
s = pi + 5 pi ((1 - M^2)^0.285 - 1), k = pi/2 + 1.96 pi (beta - 1); the moment
terms are kept incompressible. The lift terms and the pitch damping fade as
cos(alpha) (they vanish where the section is broadside); the added inertia in pitch
does not depend on the flow direction.
The impulsive compressible transients (time scale c / a, milliseconds) are not
resolved; they do not matter for the reduced frequencies of a rotor (k < 0.5).
"""

import math

from numba import njit

#: R. T. Jones's approximation of Wagner's function (NACA Report 681).
A1, B1, A2, B2 = 0.165, 0.0455, 0.335, 0.3
#: Regularising speed for coefficients as V -> 0, m/s (loads vanish like V^2).
V_REGULARISATION = 0.1
#: Highest Mach number used for beta (the model is subsonic).
MACH_MAX = 0.95


@njit(cache=True)
def inverse_speed(V):
    """Regularised 1/V, ``V / (V^2 + V_reg^2)``, 1/(m/s); finite at V = 0."""
    return V / (V * V + V_REGULARISATION * V_REGULARISATION)


@njit(cache=True)
def beta_squared(mach):
    """Prandtl-Glauert factor ``1 - M^2`` with M limited to MACH_MAX."""
    m = min(abs(mach), MACH_MAX)
    return 1.0 - m * m


@njit(cache=True)
def quasi_steady_angle(alpha, pitch_rate, V, b):
    """Quasi-steady angle at the (aerodynamic) three-quarter chord, rad.

    Parameters
    ----------
    alpha : float
        Angle of attack at the quarter chord, rad.
    pitch_rate : float
        Section pitch rate, rad/s.
    V : float
        Resultant velocity, m/s.
    b : float
        Semi-chord, m.

    Returns
    -------
    float
        ``alpha + (b q / V)(1 + cos alpha)/2``.
    """
    return quasi_steady_angle_of(alpha, math.cos(alpha), pitch_rate, inverse_speed(V), b)


@njit(cache=True)
def quasi_steady_angle_of(alpha, cos_alpha, pitch_rate, inv_v, b):
    """:func:`quasi_steady_angle` from cos(alpha) and the regularised 1/V
    (:func:`inverse_speed`)."""
    return alpha + b * pitch_rate * inv_v * 0.5 * (1.0 + cos_alpha)


@njit(cache=True)
def circulatory_rates(x1, x2, alpha_q, V, b, mach):
    """Rates of the two circulatory states and the effective angle of attack.

    Parameters
    ----------
    x1, x2 : float
        Circulatory states (lagged normal velocities), m/s.
    alpha_q : float
        Quasi-steady three-quarter-chord angle, rad.
    V : float
        Resultant velocity, m/s.
    b : float
        Semi-chord, m.
    mach : float
        Mach number.

    Returns
    -------
    dx1, dx2 : float
        State rates, m/s^2.
    alpha_e : float
        Effective angle of attack, rad.
    """
    w = V * math.sin(alpha_q)
    g = beta_squared(mach) * V / b
    dx1 = g * B1 * (A1 * w - x1)
    dx2 = g * B2 * (A2 * w - x2)
    w_e = (1.0 - A1 - A2) * w + x1 + x2
    alpha_e = alpha_q + (w_e - w) * math.cos(alpha_q) * inverse_speed(V)
    return dx1, dx2, alpha_e


@njit(cache=True)
def steady_states(alpha_q, V):
    """Circulatory states in equilibrium with a steady angle, m/s."""
    w = V * math.sin(alpha_q)
    return A1 * w, A2 * w


@njit(cache=True)
def apparent_mass_factors(mach):
    """ONERA Mach dependence of the apparent-mass lift coefficients (s, k)."""
    beta = math.sqrt(beta_squared(mach))
    s = math.pi + 5.0 * math.pi * ((beta * beta) ** 0.285 - 1.0)
    k = 0.5 * math.pi + 1.96 * math.pi * (beta - 1.0)
    return s, k


@njit(cache=True)
def noncirculatory_loads(alpha, alpha_dot, pitch_rate, pitch_acc, V, V_dot, b, mach):
    """Apparent-mass lift and quarter-chord moment coefficients.

    The ``alpha'`` of the ONERA notation is taken as the rate of the normal
    velocity, ``b (V cos(alpha) alpha_dot + V_dot sin(alpha)) / V^2``, which keeps
    the apparent-mass term of a varying free stream; the normal-force increments
    are projected on the lift direction with cos(alpha). The pitch damping fades as
    cos(alpha) (in reverse flow about the geometric quarter chord, the aerodynamic
    three-quarter chord, pure pitch has none: Theodorsen's (1/2 - a) factor), while
    the added inertia in pitch, -(3 pi/16) theta'', does not depend on the flow
    direction.

    Parameters
    ----------
    alpha : float
        Angle of attack, rad.
    alpha_dot : float
        Rate of the angle of attack, rad/s.
    pitch_rate, pitch_acc : float
        Section pitch rate (rad/s) and acceleration (rad/s^2).
    V : float
        Resultant velocity, m/s.
    V_dot : float
        Its rate, m/s^2.
    b : float
        Semi-chord, m.
    mach : float
        Mach number.

    Returns
    -------
    cl_nc, cm_nc : float
        Lift and moment coefficient increments (referred to V).
    """
    inv_v = inverse_speed(V)
    a_prime = normal_velocity_rate(math.cos(alpha), math.sin(alpha), alpha_dot, V, V_dot, b,
                                   inv_v)
    return noncirculatory_loads_of(math.cos(alpha), a_prime, pitch_rate, pitch_acc, b, inv_v,
                                   mach)


@njit(cache=True)
def normal_velocity_rate(cos_alpha, sin_alpha, alpha_dot, V, V_dot, b, inv_v):
    """The rate of the non-dimensional normal velocity per tau,
    ``b (V cos(alpha) alpha_dot + V_dot sin(alpha)) / V^2`` (1/V regularised)."""
    return b * (V * cos_alpha * alpha_dot + V_dot * sin_alpha) * inv_v * inv_v


@njit(cache=True)
def noncirculatory_loads_of(cos_alpha, a_prime, pitch_rate, pitch_acc, b, inv_v, mach):
    """:func:`noncirculatory_loads` from cos(alpha), the normal-velocity rate
    (:func:`normal_velocity_rate`) and the regularised 1/V."""
    s, k = apparent_mass_factors(mach)
    ca = cos_alpha
    q_prime = b * pitch_rate * inv_v
    q_second = b * b * pitch_acc * inv_v * inv_v
    cl_nc = ca * (s * a_prime + k * q_second)
    cm_nc = -0.25 * math.pi * ca * (a_prime + q_prime) - 3.0 * math.pi / 16.0 * q_second
    return cl_nc, cm_nc
