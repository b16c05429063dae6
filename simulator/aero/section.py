"""Blade-section aerodynamics for many sections at once: attached flow + ONERA + flap.

This is the aerodynamic model the rotor solver calls at every time step. It
combines, per section,

* the compressible indicial attached-flow states (:mod:`simulator.aero.attached_flow`,
  2 states, skipped with ``unsteady=False``: quasi-steady three-quarter-chord angle;
  the apparent-mass terms are kept in both cases),
* the ONERA separated-flow states for lift, drag and moment
  (:mod:`simulator.aero.dynamic_stall`, 6 states, skipped with ``dynamic_stall=False``),
* the static NACA 0012 tables over -180..180 deg and Mach
  (:mod:`simulator.aero.tables`),
* the trailing-edge flap increments (:mod:`simulator.aero.flap`).

Combination (Friedmann's group: RFA/indicial attached flow with ONERA separated
flow, paper section II.B). With alpha_E the lagged effective angle:

``dynamic_stall=False``
    C_L = C_L,static(alpha_E) + C_L,nc; C_D = C_D,static(alpha_E);
    C_M = C_M,static(alpha_E) + C_M,nc.
``dynamic_stall=True``
    C_L = C_L,linear(alpha_E) (1 + y) + C_L,nc, y the ONERA lift-ratio state;
    C_D = C_D,linear + C_D2 and C_M = C_M,linear(alpha_E) + C_M,nc + C_M2, the
    ONERA states driven by the static departure at the instantaneous alpha. Outside
    the ONERA range of validity (|alpha| > 30..40 deg, reverse flow, normal-velocity
    rates above 0.05..0.1 per tau; weight g of :func:`simulator.aero.dynamic_stall.validity`)
    the ONERA part of the output blends into the ``dynamic_stall=False`` value. In
    steady flow both return the static tables (lift within 0.004, see
    :mod:`simulator.aero.dynamic_stall`).

Flap increments (lift, moment, drag; the equivalent angle joins alpha_E) fade as
max(cos alpha, 0), i.e. vanish in reverse flow. The ONERA departure is evaluated at
alpha plus the flap's steady equivalent angle (T10/pi) delta, so that a deflected
flap stalls the section earlier and both switches return the same steady lift.

Interface
---------
``n_states(dynamic_stall, unsteady) -> int``
    States per section: 2 (unsteady) + 6 (dynamic stall).
``initial_states(n_sec, dynamic_stall, unsteady) -> ndarray (n_sec, n_x)``
    Zeros.
``equilibrium_states(alpha, V, mach, b, dynamic_stall, unsteady) -> ndarray``
    States in equilibrium with steady (alpha, V, Mach) per section.
``rates_and_loads(x, V, V_dot, alpha, alpha_dot, pitch_rate, mach, b, delta=None,
delta_dot=None, dynamic_stall=True, unsteady=True, pitch_acc=None, delta_ddot=None,
flap_chord_ratio=0.2) -> (xdot, cl, cd, cm)``
    All per-section arrays of length n_sec, x of shape (n_sec, n_x); xdot = dx/dt
    in 1/s (times the state's unit). V resultant velocity, m/s (>= 0); V_dot, m/s^2;
    alpha angle of attack at the quarter chord, rad, any value (reverse flow
    included); alpha_dot, rad/s; pitch_rate and pitch_acc (optional, default 0)
    the section's pitch rate (rad/s) and acceleration (rad/s^2); mach; b semi-chord
    (m); delta, delta_dot, delta_ddot the flap deflection (rad, positive trailing
    edge down), rate and acceleration (None = no flap / zero). cl normal to V, cd
    along V, cm about the quarter chord positive nose up, all referred to
    1/2 rho V^2 (2 b). As V -> 0 the coefficients stay finite (regularised 1/V),
    so loads vanish like V^2.
``pitch_oscillation(...)``
    Two-dimensional driver for a prescribed pitch oscillation about the quarter
    chord (used by ``rotoropt airfoil`` and the tests).

States per section, in order: [x1, x2] (m/s) if unsteady, then
[y, y', C_D2, C_D2', C_M2, C_M2'] if dynamic stall (y = C_L2 / C_L,linear).
"""

import functools
import math
from typing import NamedTuple

import numpy as np
from numba import njit

from simulator.aero import attached_flow
from simulator.aero import dynamic_stall as onera
from simulator.aero import flap as flap_aero
from simulator.aero import tables as airfoil_tables

#: Speed of sound used by the two-dimensional driver (sea level ISA), m/s.
SPEED_OF_SOUND = 340.294
#: Free stream of the driver at M = 0 (only the reduced frequency matters), m/s.
INCOMPRESSIBLE_SPEED = 50.0


def n_states(dynamic_stall: bool, unsteady: bool) -> int:
    """Number of aerodynamic states per section.

    Parameters
    ----------
    dynamic_stall : bool
        ONERA separated-flow states (6).
    unsteady : bool
        Attached-flow circulatory states (2).

    Returns
    -------
    int
    """
    return 2 * bool(unsteady) + 6 * bool(dynamic_stall)


def initial_states(n_sec: int, dynamic_stall: bool, unsteady: bool) -> np.ndarray:
    """Zero states for ``n_sec`` sections, shape (n_sec, n_x)."""
    return np.zeros((n_sec, n_states(dynamic_stall, unsteady)))


@functools.lru_cache(maxsize=16)
def flap_constants(chord_ratio: float) -> np.ndarray:
    """Theodorsen constants of a flap of ``chord_ratio`` (flap chord / chord), cached."""
    return flap_aero.theodorsen_constants(chord_ratio)


class SectionModel(NamedTuple):
    """The model switches and constants of the section kernel (:func:`section_rates`).

    ``dynamic_stall`` and ``unsteady`` fix the state layout (:func:`n_states`);
    ``flap`` says whether the flap terms are computed, with the Theodorsen
    constants ``flap_constants`` (:func:`flap_constants`); ``tables`` the
    static airfoil tables.
    """

    dynamic_stall: bool
    unsteady: bool
    flap: bool
    flap_constants: np.ndarray
    tables: airfoil_tables.AirfoilTables


class SectionFlow(NamedTuple):
    """The flow at every section, arrays (n_sec,) (module docstring, "Interface").

    ``V`` resultant velocity (m/s) and ``V_dot`` its rate (m/s^2); ``alpha``
    the angle of attack at the quarter chord (rad) and ``alpha_dot`` its rate
    (rad/s); ``pitch_rate`` (rad/s) and ``pitch_acc`` (rad/s^2) of the
    section; ``mach``; ``semi_chord`` b (m); ``delta``, ``delta_dot``,
    ``delta_ddot`` the flap deflection (rad, trailing edge down) and its
    rates (rad/s, rad/s^2).
    """

    V: np.ndarray
    V_dot: np.ndarray
    alpha: np.ndarray
    alpha_dot: np.ndarray
    pitch_rate: np.ndarray
    pitch_acc: np.ndarray
    mach: np.ndarray
    semi_chord: np.ndarray
    delta: np.ndarray
    delta_dot: np.ndarray
    delta_ddot: np.ndarray


class SectionOutput(NamedTuple):
    """What :func:`section_rates` fills: state rates ``xdot`` (n_sec, n_x), d x / dt, and
    the coefficients ``cl``, ``cd``, ``cm`` (n_sec,), referred to 1/2 rho V^2 (2 b)."""

    xdot: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray


@njit(cache=True)
def section_rates(x, flow, model, out):
    """State rates and coefficients of every section (module docstring) into ``out``.

    ``x`` (n_sec, n_x) the aerodynamic states, ``flow`` a :class:`SectionFlow`,
    ``model`` a :class:`SectionModel`, ``out`` a :class:`SectionOutput`.

    Every array is taken out of its record once, before the loop: numba
    counts a reference at each access of a record's array, which inside the
    loop cost a third of the time.
    """
    flap_c = model.flap_constants
    dynamic_stall, unsteady, has_flap = model.dynamic_stall, model.unsteady, model.flap
    tables = model.tables
    alpha0, dalpha, mach0, dmach = tables.alpha0, tables.dalpha, tables.mach0, tables.dmach
    cl_t, cd_t, cm_t = tables.cl, tables.cd, tables.cm
    V, V_dot, alpha, alpha_dot_s = flow.V, flow.V_dot, flow.alpha, flow.alpha_dot
    pitch_rate, pitch_acc, mach_s, semi_chord = (flow.pitch_rate, flow.pitch_acc, flow.mach,
                                                 flow.semi_chord)
    delta, delta_dot, delta_ddot = flow.delta, flow.delta_dot, flow.delta_ddot
    xdot, cl, cd, cm = out.xdot, out.cl, out.cd, out.cm
    j0 = 2 if unsteady else 0
    for i in range(V.size):
        Vi = max(V[i], 0.0)
        b = semi_chord[i]
        mach = mach_s[i]
        alpha_dot = alpha_dot_s[i]
        inv_v = attached_flow.inverse_speed(Vi)
        a = airfoil_tables.wrap_angle(alpha[i])
        sa, ca = math.sin(a), math.cos(a)  # once per section: every model below takes them
        alpha_q = attached_flow.quasi_steady_angle_of(a, ca, pitch_rate[i], inv_v, b)
        cl_f = 0.0
        cm_f = 0.0
        cd_f = 0.0
        a_sep = a
        if has_flap:
            fade = max(ca, 0.0)
            a_sep = a + fade * flap_c[7] / math.pi * delta[i]
            beta = math.sqrt(attached_flow.beta_squared(mach))
            a_f, cl_f, cm_f, cd_f = flap_aero.flap_loads(
                delta[i], delta_dot[i], delta_ddot[i], inv_v, b, beta, flap_c
            )
            alpha_q += fade * a_f
            cl_f *= fade
            cm_f *= fade
            cd_f *= fade
        if unsteady:
            dx1, dx2, alpha_e = attached_flow.circulatory_rates(
                x[i, 0], x[i, 1], alpha_q, Vi, b, mach
            )
            xdot[i, 0] = dx1
            xdot[i, 1] = dx2
        else:
            alpha_e = alpha_q
        w_rate = attached_flow.normal_velocity_rate(ca, sa, alpha_dot, Vi, V_dot[i], b, inv_v)
        cl_nc, cm_nc = attached_flow.noncirculatory_loads_of(
            ca, w_rate, pitch_rate[i], pitch_acc[i], b, inv_v, mach
        )
        if dynamic_stall:
            a_dep = onera.departure_angle(a_sep)
            a0, k0, cd_zero = airfoil_tables.attached_constants(mach)
            cl_s, cd_s, cm_s = airfoil_tables.interpolate(a_dep, mach, alpha0, dalpha, mach0,
                                                          dmach, cl_t, cd_t, cm_t)
            if a_dep == a:
                cl_l, cd_l, cm_l = airfoil_tables.attached_coefficients(sa, ca, a0, k0, cd_zero)
            else:
                cl_l, cd_l, cm_l = airfoil_tables.attached_coefficients(
                    math.sin(a_dep), math.cos(a_dep), a0, k0, cd_zero)
            d_l = cl_l - cl_s
            g = onera.validity(a_sep, w_rate)
            ar, rr, er = onera.stall_coefficients(d_l)
            ratio = onera.lift_scale(cl_l)
            for j, dc, e, sc in (
                (j0, d_l, er, ratio),
                (j0 + 2, cd_l - cd_s, 0.0, 1.0),
                (j0 + 4, cm_l - cm_s, 0.0, 1.0),
            ):
                y1d, y2d = onera.separated_rates(
                    x[i, j], x[i, j + 1], dc, w_rate, ar, rr, e, Vi, b, sc, g
                )
                xdot[i, j] = y1d
                xdot[i, j + 1] = y2d
            cl_e, cd_e, cm_e = airfoil_tables.attached_coefficients(
                math.sin(alpha_e), math.cos(alpha_e), a0, k0, cd_zero)
            cl_e = cl_e * (1.0 + x[i, j0])
            cd_e += x[i, j0 + 2]
            cm_e += x[i, j0 + 4]
            if g < 1.0:
                cl_q, cd_q, cm_q = airfoil_tables.interpolate(alpha_e, mach, alpha0, dalpha, mach0,
                                                              dmach, cl_t, cd_t, cm_t)
                cl_e = g * cl_e + (1.0 - g) * cl_q
                cd_e = g * cd_e + (1.0 - g) * cd_q
                cm_e = g * cm_e + (1.0 - g) * cm_q
            cl[i] = cl_e + cl_nc + cl_f
            cd[i] = cd_e + cd_f
            cm[i] = cm_e + cm_nc + cm_f
        else:
            cl_e, cd_e, cm_e = airfoil_tables.interpolate(alpha_e, mach, alpha0, dalpha, mach0,
                                                          dmach, cl_t, cd_t, cm_t)
            cl[i] = cl_e + cl_nc + cl_f
            cd[i] = cd_e + cd_f
            cm[i] = cm_e + cm_nc + cm_f


def section_model(dynamic_stall: bool, unsteady: bool, flap_chord_ratio: float | None
                  ) -> SectionModel:
    """The :class:`SectionModel` of these switches (``flap_chord_ratio`` None: no flap)."""
    return SectionModel(
        dynamic_stall=bool(dynamic_stall), unsteady=bool(unsteady),
        flap=flap_chord_ratio is not None,
        flap_constants=flap_constants(0.2 if flap_chord_ratio is None else
                                      float(flap_chord_ratio)),
        tables=airfoil_tables.default_tables(),
    )


def _arr(v, n):
    """``v`` as a writable contiguous float64 array (n,) (one signature of the kernel)."""
    if (type(v) is np.ndarray and v.dtype == np.float64 and v.shape == (n,)
            and v.flags.c_contiguous and v.flags.writeable):
        return v
    return np.array(np.broadcast_to(np.asarray(v, dtype=np.float64), (n,)))


def rates_and_loads(x, V, V_dot, alpha, alpha_dot, pitch_rate, mach, b, delta=None,
                    delta_dot=None, dynamic_stall=True, unsteady=True, pitch_acc=None,
                    delta_ddot=None, flap_chord_ratio=0.2):
    """State rates and section coefficients for all sections (see the module docstring).

    Parameters
    ----------
    x : ndarray, shape (n_sec, n_x)
        Aerodynamic states.
    V, V_dot : array_like
        Resultant velocity (m/s, >= 0) and its rate (m/s^2).
    alpha, alpha_dot : array_like
        Angle of attack at the quarter chord (rad, -pi..pi) and its rate (rad/s).
    pitch_rate : array_like
        Section pitch rate, rad/s.
    mach : array_like
        Mach number.
    b : array_like
        Semi-chord, m.
    delta, delta_dot : array_like, optional
        Flap deflection (rad) and rate (rad/s); None means no flap.
    dynamic_stall, unsteady : bool
        Model switches (they fix the state layout, see :func:`n_states`).
    pitch_acc, delta_ddot : array_like, optional
        Pitch acceleration and flap acceleration (rad/s^2); None means zero.
    flap_chord_ratio : float
        Flap chord / chord.

    Returns
    -------
    xdot : ndarray, shape (n_sec, n_x)
        dx/dt.
    cl, cd, cm : ndarray, shape (n_sec,)
        Section coefficients.
    """
    if not (type(x) is np.ndarray and x.dtype == np.float64 and x.flags.c_contiguous):
        x = np.ascontiguousarray(x, dtype=np.float64)
    n = x.shape[0]
    zeros = np.zeros(n)
    has_flap = delta is not None
    flow = SectionFlow(
        V=_arr(V, n), V_dot=_arr(V_dot, n), alpha=_arr(alpha, n), alpha_dot=_arr(alpha_dot, n),
        pitch_rate=_arr(pitch_rate, n),
        pitch_acc=zeros if pitch_acc is None else _arr(pitch_acc, n), mach=_arr(mach, n),
        semi_chord=_arr(b, n), delta=_arr(delta, n) if has_flap else zeros,
        delta_dot=_arr(delta_dot, n) if delta_dot is not None else zeros,
        delta_ddot=_arr(delta_ddot, n) if delta_ddot is not None else zeros,
    )
    out = SectionOutput(np.zeros_like(x), np.empty(n), np.empty(n), np.empty(n))
    section_rates(x, flow, section_model(dynamic_stall, unsteady,
                                         flap_chord_ratio if has_flap else None), out)
    return out


def equilibrium_states(alpha, V, mach, b, dynamic_stall=True, unsteady=True):
    """States in equilibrium with a steady angle and speed (no pitch rate, no flap).

    Parameters
    ----------
    alpha, V, mach, b : array_like
        Per-section angle (rad), speed (m/s), Mach number and semi-chord (m).
    dynamic_stall, unsteady : bool
        Model switches.

    Returns
    -------
    ndarray, shape (n_sec, n_x)
    """
    alpha = np.atleast_1d(np.asarray(alpha, dtype=float))
    n = alpha.size
    x = initial_states(n, dynamic_stall, unsteady)
    V = _arr(V, n)
    if unsteady:
        w = V * np.sin(alpha)
        x[:, 0] = attached_flow.A1 * w
        x[:, 1] = attached_flow.A2 * w
    if dynamic_stall:
        j0 = 2 if unsteady else 0
        mach = _arr(mach, n)
        a_dep = np.array([onera.departure_angle(a) for a in np.angle(np.exp(1j * alpha))])
        cl_s, cd_s, cm_s = airfoil_tables.static_coefficients(a_dep, mach)
        for i in range(n):
            cl_l, cd_l, cm_l = airfoil_tables.attached_extrapolation(a_dep[i], mach[i])
            x[i, j0] = (cl_s[i] - cl_l) * onera.lift_scale(cl_l)
            x[i, j0 + 2] = cd_s[i] - cd_l
            x[i, j0 + 4] = cm_s[i] - cm_l
    return x


def pitch_oscillation(alpha_mean, alpha_amp, k, mach, cycles=4, dynamic_stall=True,
                      unsteady=True, semi_chord=0.5, steps_per_cycle=None):
    """Pitch oscillation about the quarter chord of one section, integrated in time.

    ``alpha = alpha_mean + alpha_amp sin(omega t)``, ``omega = k V / b``, started from
    the equilibrium at ``alpha_mean`` and integrated with the classical fourth-order
    Runge-Kutta scheme; the last cycle is returned.

    Parameters
    ----------
    alpha_mean, alpha_amp : float
        Mean angle and amplitude, rad.
    k : float
        Reduced frequency omega b / V (> 0).
    mach : float
        Mach number (0 = incompressible: V = 50 m/s).
    cycles : int
        Number of cycles integrated (>= 1).
    dynamic_stall, unsteady : bool
        Model switches.
    semi_chord : float
        Semi-chord b, m.
    steps_per_cycle : int, optional
        Time steps per cycle; default ``max(360, 40 / k)`` rounded up.

    Returns
    -------
    dict
        ``phase`` (omega t over the last cycle, rad, uniform, [0, 2 pi)), ``alpha``
        (rad), ``cl``, ``cd``, ``cm`` (ndarrays) and ``states`` (n, n_x).
    """
    V = mach * SPEED_OF_SOUND if mach > 0 else INCOMPRESSIBLE_SPEED
    b = semi_chord
    omega = k * V / b
    n = steps_per_cycle or max(360, int(math.ceil(40.0 / k)))
    dt = 2.0 * math.pi / omega / n

    def motion(t):
        s, c = math.sin(omega * t), math.cos(omega * t)
        return alpha_mean + alpha_amp * s, alpha_amp * omega * c, -alpha_amp * omega**2 * s

    def f(t, x):
        a, a_dot, a_ddot = motion(t)
        return rates_and_loads(
            x, V, 0.0, a, a_dot, a_dot, mach, b, dynamic_stall=dynamic_stall,
            unsteady=unsteady, pitch_acc=a_ddot,
        )

    x = equilibrium_states(alpha_mean, V, mach, b, dynamic_stall, unsteady)
    out = {name: np.empty(n) for name in ("alpha", "cl", "cd", "cm")}
    out["states"] = np.empty((n, x.shape[1]))
    total = cycles * n
    for step in range(total):
        t = step * dt
        k1, cl, cd, cm = f(t, x)
        if step >= total - n:
            j = step - (total - n)
            out["alpha"][j] = motion(t)[0]
            out["cl"][j], out["cd"][j], out["cm"][j] = cl[0], cd[0], cm[0]
            out["states"][j] = x[0]
        k2 = f(t + 0.5 * dt, x + 0.5 * dt * k1)[0]
        k3 = f(t + 0.5 * dt, x + 0.5 * dt * k2)[0]
        k4 = f(t + dt, x + dt * k3)[0]
        x = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    out["phase"] = 2.0 * math.pi * np.arange(n) / n
    return out
