"""The rotor of one design: modal blade equations, stations, constants, trim controls.

The blade is represented by its rotating normal modes (:mod:`simulator.structure.modes`,
or one rigid flap mode for ``[models] elastic = false``); each modal
coordinate obeys

    q_k'' + 2 zeta_k nu_k q_k' + nu_k^2 q_k = Q_k / Omega^2

with ' = d/dpsi, psi = Omega t, nu_k = omega_k / Omega, and Q_k the
generalized force of the loads per unit length that the linear modal model
does not contain: the section aerodynamics (:mod:`simulator.aero.section`),
the centrifugal load of the precone and of the centre-of-mass offset, the
propeller moment of the pitch and pretwist, the inertia of the prescribed
pitch motion, and the Coriolis loads (precone and flap foreshortening, the
nonlinear flap-lag coupling of hingeless blades). The aerodynamic states of
every section and the inflow states (:mod:`simulator.inflow`) are integrated
with the modal states in first-order form over azimuth. All N_b blades are
marched together (vectorised), so that the dynamic inflow sees the lift of
every blade.

Frames and signs (the rotating, preconed blade frame): x along the preconed
blade axis, y in the direction of rotation (lead), z up; ``w`` flap up,
``v`` lead, ``phi`` nose-up elastic twist. The blade azimuth psi is zero over
the tail, positive in the direction of rotation (90 deg advancing).

Velocities at a section, per tip speed Omega R (Johnson, *Helicopter Theory*,
1980, sec. 5.2; Leishman, *Principles of Helicopter Aerodynamics*, 2006,
ch. 3): U_T = r + mu_x sin psi + v_dot, U_P = lambda + w_dot + mu_x cos psi
(beta_p + w'), lambda = mu sin(alpha_s) + lambda_i; angle of attack
alpha = theta - atan2(U_P, U_T), theta = theta_0 + theta_1c cos psi +
theta_1s sin psi + pretwist + phi.

Time integration (:mod:`simulator.rotor.kernels`, :mod:`simulator.rotor.march`):
classical fourth-order Runge-Kutta with a fixed azimuth step (``[numerics]
azimuth_step_deg``), split into sub-steps only where the fastest retained
mode or the fastest aerodynamic lag would leave the accurate range (at 5 deg
one step suffices: the 4/rev hub loads agree with four sub-steps within
0.5 %). The apparent-mass terms need the blade accelerations in alpha_dot;
they use the accelerations of the previous rate evaluation (the apparent
mass is about 1 % of the blade mass). The section pitching moment is
transferred from the quarter chord to the elastic axis with the
aerodynamic-centre offset of the blade properties. The axial mode is treated
quasi-statically (:func:`integrated_modes`).

This module holds what is fixed during the response of one design
(:class:`RotorSetup`, built by :func:`build_setup`) and the named records the
compiled kernels take (``RotorSetup.kernel``).
"""

import functools
import math
from dataclasses import dataclass, field, replace

import numpy as np

from simulator.aero import section as section_aero
from simulator.config import Config
from simulator.inflow import TabulatedInflow, make_inflow, momentum_inflow
from simulator.inflow.free_wake.rotor_wake import drees_table
from simulator.inflow.interface import InflowKernel
from simulator.rotor.kernels import (
    AeroStations,
    FlapKernel,
    ModalOperators,
    PitchInputs,
    RotorConstants,
    RotorKernel,
    StateLayout,
    state_layout,
)
from simulator.structure.modes import ModalModel

#: Fastest aerodynamic lag per V / b: the attached-flow pole b_2 beta^2 <= 0.3
#: (Jones 1940) and the ONERA separated-flow damping a_0 = 0.3 (Petot 1989).
AERO_FASTEST_LAG = 0.3


@dataclass(frozen=True)
class Controls:
    """Trim unknowns, rad: main-rotor pitch, shaft attitude, tail-rotor collective.

    ``alpha_shaft`` is the forward tilt of the shaft (nose down), ``phi_shaft``
    the roll of the shaft towards the advancing (starboard) side.
    """

    theta0: float
    theta1c: float
    theta1s: float
    alpha_shaft: float
    phi_shaft: float = 0.0
    theta_tail: float = 0.0

    def as_array(self) -> np.ndarray:
        return np.array([self.theta0, self.theta1c, self.theta1s, self.alpha_shaft,
                         self.phi_shaft, self.theta_tail])

    @staticmethod
    def from_array(x) -> "Controls":
        return Controls(*(float(v) for v in x))


@dataclass(frozen=True)
class RotorSetup:
    """Everything fixed during the response of one design (SI unless noted).

    Aerodynamic stations (``*_a``) are Gauss-Legendre points over the lifting
    span (``root_cutout`` to the tip), ``r_a`` in r/R with the quadrature
    weights ``dr_a`` (r/R); the structural grid (``*_s``) is the stations of
    the modal model (m), integrated with the trapezoidal rule (weights
    ``dr_s``, m). Mode shapes at the aerodynamic stations: ``w_a``, ``dw_a``,
    ``v_a``, ``dv_a``, ``phi_a`` (n_m, n_a); on the structural grid ``w_s``,
    ``dw_s``, ``v_s``, ``u_s``, ``phi_s``.

    Trailing-edge flap (:func:`with_flap`): ``flap_coverage`` is the
    fraction of each station's quadrature strip inside the flap span,
    ``flap_u`` the harmonic amplitudes of Eq. 13 (rad; None: no flap, the
    section model runs without flap terms), ``flap_mass`` its mass per span
    (kg/m), ``flap_arm`` the distance of its centre of mass aft of the
    elastic axis at each station (m) and ``flap_cg`` that of its centre of
    mass aft of the hinge (m).

    Derived on construction: ``layout`` (:class:`~simulator.rotor.kernels.StateLayout`),
    ``kernel`` (:class:`~simulator.rotor.kernels.RotorKernel`) and
    ``inflow_kernel`` (the inflow model's compiled record).
    """

    n_blades: int
    omega: float
    radius: float
    chord: float
    rho: float
    sound_speed: float
    precone: float
    mu: float
    dynamic_stall: bool
    unsteady: bool
    steps_per_rev: int
    substeps: int
    modal: ModalModel
    r_a: np.ndarray
    dr_a: np.ndarray
    twist_a: np.ndarray
    ac_a: np.ndarray
    w_a: np.ndarray
    dw_a: np.ndarray
    v_a: np.ndarray
    dv_a: np.ndarray
    phi_a: np.ndarray
    r_s: np.ndarray
    dr_s: np.ndarray
    mass_s: np.ndarray
    eg_s: np.ndarray
    ip_s: np.ndarray
    dI_s: np.ndarray
    twist_s: np.ndarray
    w_s: np.ndarray
    dw_s: np.ndarray
    v_s: np.ndarray
    u_s: np.ndarray
    phi_s: np.ndarray
    inflow: object
    operators: ModalOperators
    flap_coverage: np.ndarray
    flap_harmonics: np.ndarray
    flap_u: np.ndarray | None = None
    flap_chord_ratio: float = 0.2
    flap_mass: float = 0.0
    flap_arm: np.ndarray | None = None
    flap_cg: float = 0.0
    layout: StateLayout = field(init=False, repr=False)
    kernel: RotorKernel = field(init=False, repr=False)
    inflow_kernel: InflowKernel = field(init=False, repr=False)

    def __post_init__(self):
        n_aero = section_aero.n_states(self.dynamic_stall, self.unsteady)
        na = self.r_a.size
        object.__setattr__(self, "layout", state_layout(self.n_blades, self.n_modes, na,
                                                        n_aero, self.inflow.n_states))
        object.__setattr__(self, "inflow_kernel", self.inflow.kernel())
        object.__setattr__(self, "kernel", _rotor_kernel(self))

    @property
    def n_modes(self) -> int:
        return self.operators.stiffness.size

    @property
    def n_inflow(self) -> int:
        return self.inflow.n_states

    @property
    def aero_shape(self) -> tuple[int, int]:
        """Shape of the aerodynamic states, (n_b n_a, n_x)."""
        return (self.n_blades * self.r_a.size, self.layout.n_aero)

    @property
    def blade_phase(self) -> np.ndarray:
        return 2.0 * np.pi * np.arange(self.n_blades) / self.n_blades


def _rotor_kernel(setup: RotorSetup) -> RotorKernel:
    """The compiled kernels' record of ``setup``."""
    R = setup.radius
    deflected = setup.flap_u is not None
    empty = np.zeros((0, 0))
    if deflected:
        shapes = flap_shapes(setup)
        inverse = np.linalg.inv(np.eye(setup.n_modes) + flap_mass_matrix(setup))
    else:
        shapes = inverse = empty
    flap = FlapKernel(
        deflected=deflected,
        massive=deflected and setup.flap_mass > 0.0,
        u=np.asarray(setup.flap_u, dtype=float) if deflected else np.zeros(0),
        harmonics=np.asarray(setup.flap_harmonics, dtype=np.int64),
        coverage=np.ascontiguousarray(setup.flap_coverage, dtype=float),
        mass=float(setup.flap_mass),
        cg_aft_of_hinge=float(setup.flap_cg),
        arm=np.ascontiguousarray(setup.flap_arm if setup.flap_arm is not None
                                 else np.zeros(setup.r_a.size)),
        shapes=np.ascontiguousarray(shapes),
        mass_inverse=np.ascontiguousarray(inverse),
    )
    return RotorKernel(
        constants=RotorConstants(
            omega=float(setup.omega), radius=float(R), rho=float(setup.rho),
            chord=float(setup.chord), sound_speed=float(setup.sound_speed),
            sin_precone=math.sin(setup.precone), cos_precone=math.cos(setup.precone),
        ),
        stations=AeroStations(
            r=setup.r_a, dr=setup.dr_a, twist=setup.twist_a, ac_offset=setup.ac_a,
            w=setup.w_a, dw=setup.dw_a, v=setup.v_a, dv=setup.dv_a, phi=setup.phi_a,
            semi_chord=np.full(setup.n_blades * setup.r_a.size, 0.5 * setup.chord),
        ),
        modes=setup.operators,
        flap=flap,
        section=section_aero.section_model(setup.dynamic_stall, setup.unsteady,
                                           setup.flap_chord_ratio if deflected else None),
    )


def rigid_flap_model(modal: ModalModel, flap_frequency: float) -> ModalModel:
    """One rigid flap mode about the hub offset, for ``[models] elastic = false``.

    The blade rotates rigidly about the clamp with an equivalent root spring
    that gives the rotating flap frequency ``flap_frequency`` (/rev); the
    shape is normalized to unit generalized mass, w = (r - e) / sqrt(I_beta),
    I_beta = integral m (r - e)^2 dr.

    Parameters
    ----------
    modal : ModalModel
        The elastic model (for its stations, properties and rotor speed).
    flap_frequency : float
        Rotating flap frequency nu_beta, /rev.
    """
    r = modal.r
    props = modal.properties
    m = props.at("mass", r)
    arm = r - r[0]
    inertia = float(np.trapezoid(m * arm**2, r))
    shape = arm / math.sqrt(inertia)
    z = np.zeros((1, r.size))
    return ModalModel(
        omega=np.array([flap_frequency * modal.rotor_speed]),
        rotor_speed=modal.rotor_speed,
        kind=("flap",),
        index=(1,),
        damping=np.zeros(1),
        r=r,
        w=shape[None, :],
        dw=np.full((1, r.size), 1.0 / math.sqrt(inertia)),
        d2w=z,
        v=z,
        dv=z,
        d2v=z,
        phi=z,
        dphi=z,
        u=z,
        du=z,
        properties=props,
    )


def integrated_modes(modal: ModalModel) -> ModalModel:
    """The modes the response integrates: all but the axial ones.

    The axial mode (about 12/rev) has no aerodynamic forcing and no damping;
    its only load is the Coriolis force of the lag velocity. It is treated
    quasi-statically: its static response is the centrifugal elongation,
    which :mod:`simulator.structure.stress` takes from the tension directly.
    """
    keep = [i for i, k in enumerate(modal.kind) if k != "axial"]
    fields = {name: getattr(modal, name)[keep] for name in
              ("omega", "damping", "w", "dw", "d2w", "v", "dv", "d2v", "phi", "dphi", "u", "du")}
    return replace(modal, kind=tuple(modal.kind[i] for i in keep),
                   index=tuple(modal.index[i] for i in keep), **fields)


def _hermite(r, f, df, x):
    """Piecewise cubic Hermite interpolation of the rows of ``f`` (slopes ``df``) at ``x``.

    On the interval [r_j, r_j+1] of length h, with t = (x - r_j) / h:
    f = (2t^3 - 3t^2 + 1) f_j + (t^3 - 2t^2 + t) h f'_j + (-2t^3 + 3t^2) f_j+1
    + (t^3 - t^2) h f'_j+1 (the basis of scipy's CubicHermiteSpline).
    """
    j = np.clip(np.searchsorted(r, x, side="right") - 1, 0, r.size - 2)
    h = r[j + 1] - r[j]
    t = (x - r[j]) / h
    t2, t3 = t * t, t * t * t
    return ((2.0 * t3 - 3.0 * t2 + 1.0) * f[:, j] + (t3 - 2.0 * t2 + t) * h * df[:, j]
            + (-2.0 * t3 + 3.0 * t2) * f[:, j + 1] + (t3 - t2) * h * df[:, j + 1])


def _linear(r, f, x):
    return np.array([np.interp(x, r, fk) for fk in f])


def build_setup(config: Config, modal: ModalModel) -> RotorSetup:
    """Precompute stations, mode shapes and constants for the response.

    Parameters
    ----------
    config : Config
        Simulator configuration.
    modal : ModalModel
        Modes to use (elastic, or :func:`rigid_flap_model`); axial modes are
        dropped (:func:`integrated_modes`).
    """
    modal = integrated_modes(modal)
    rotor, flight, models, numerics = config.rotor, config.flight, config.models, config.numerics
    R = rotor.radius
    Omega = rotor.omega
    props = modal.properties
    x, wts = np.polynomial.legendre.leggauss(numerics.aero_stations)
    cut = rotor.root_cutout
    r_a = cut + 0.5 * (1.0 - cut) * (x + 1.0)
    dr_a = 0.5 * (1.0 - cut) * wts
    ra_m = r_a * R
    r_s = modal.r
    dr_s = np.zeros_like(r_s)
    h = np.diff(r_s)
    dr_s[:-1] += 0.5 * h
    dr_s[1:] += 0.5 * h
    nu = modal.omega / Omega
    n_per_rev = max(1, round(360.0 / numerics.azimuth_step_deg / rotor.n_blades))
    steps = n_per_rev * rotor.n_blades
    h_psi = 2.0 * math.pi / steps
    # RK4 stays accurate for h * rate below ~1.5: the fastest mode, and the
    # fastest aerodynamic lag ~ V / b at the advancing tip (rates in 1/s).
    aero_rate = (1.0 + flight.mu) * R / (0.5 * rotor.chord) * AERO_FASTEST_LAG
    fastest = max(float(nu.max()), aero_rate)
    substeps = max(1, math.ceil(h_psi * fastest / 1.5))
    w_a = _hermite(r_s, modal.w, modal.dw, ra_m)
    dw_a = _hermite(r_s, modal.dw, modal.d2w, ra_m)
    v_a = _hermite(r_s, modal.v, modal.dv, ra_m)
    dv_a = _hermite(r_s, modal.dv, modal.d2v, ra_m)
    phi_a = _linear(r_s, modal.phi, ra_m)
    twist_a = props.at("twist", ra_m)
    ac_a = props.at("ac_offset", ra_m)
    mass_s, eg_s = props.at("mass", r_s), props.at("cg_offset", r_s)
    ip_s, twist_s = props.at("polar_inertia", r_s), props.at("twist", r_s)
    dI_s = props.at("mass_inertia_lag", r_s) - props.at("mass_inertia_flap", r_s)
    flap = config.flap
    hinge = (1.0 - flap.chord_ratio) * rotor.chord
    flap_cg = flap.cg_aft_of_hinge * flap.chord_ratio * rotor.chord
    # elastic axis at the quarter chord plus the aerodynamic-centre offset from the leading edge
    flap_arm = hinge + flap_cg - (0.25 * rotor.chord + ac_a)
    c = np.ascontiguousarray
    return RotorSetup(
        n_blades=rotor.n_blades,
        omega=Omega,
        radius=R,
        chord=rotor.chord,
        rho=flight.air_density,
        sound_speed=flight.speed_of_sound,
        precone=math.radians(rotor.precone_deg),
        mu=flight.mu,
        dynamic_stall=models.dynamic_stall,
        unsteady=models.unsteady,
        steps_per_rev=steps,
        substeps=substeps,
        modal=modal,
        r_a=r_a,
        dr_a=dr_a,
        twist_a=twist_a,
        ac_a=ac_a,
        w_a=c(w_a),
        dw_a=c(dw_a),
        v_a=c(v_a),
        dv_a=c(dv_a),
        phi_a=c(phi_a),
        r_s=r_s,
        dr_s=dr_s,
        mass_s=mass_s,
        eg_s=eg_s,
        ip_s=ip_s,
        dI_s=dI_s,
        twist_s=twist_s,
        w_s=modal.w,
        dw_s=modal.dw,
        v_s=modal.v,
        u_s=modal.u,
        phi_s=modal.phi,
        inflow=_inflow_model(config, r_a, steps),
        operators=structural_operators(modal, r_s, dr_s, mass_s, eg_s, ip_s, dI_s, twist_s,
                                       math.radians(rotor.precone_deg)),
        flap_coverage=flap_coverage(r_a, dr_a, cut, flap.center, flap.span),
        flap_harmonics=np.array(flap.harmonics, dtype=np.int64),
        flap_chord_ratio=flap.chord_ratio,
        flap_mass=flap.mass_per_span,
        flap_arm=flap_arm,
        flap_cg=flap_cg,
    )


@functools.lru_cache(maxsize=16)
def _state_inflow(kind: str, n_blades: int):
    """The state inflow model ``kind``, built once (immutable; Peters-He's skewed-wake
    coefficients take a few milliseconds)."""
    return make_inflow(kind, n_blades)


def _inflow_model(config: Config, r_a: np.ndarray, steps: int):
    """The configured inflow model; for the free wake its starting table.

    The free wake (:mod:`simulator.rotor.wake_trim`) marches the response
    with a table; a cold start has Glauert's momentum inflow at the weight
    with Drees' gradients, at the shaft tilt balancing the fuselage drag.
    """
    if config.models.inflow != "free-wake":
        return _state_inflow(config.models.inflow, config.rotor.n_blades)
    flight = config.flight
    alpha = math.atan(0.5 * flight.mu**2 * config.fuselage.cdf / flight.CW)
    table = drees_table(flight.CW, flight.mu, alpha, r_a, steps)
    return TabulatedInflow(config.rotor.n_blades, r_a, table)


def structural_operators(modal: ModalModel, r: np.ndarray, dr: np.ndarray, mass: np.ndarray,
                         eg: np.ndarray, ip: np.ndarray, dI: np.ndarray, twist: np.ndarray,
                         precone: float) -> ModalOperators:
    """Modal projections of the structural loads of the modal equations.

    The inertial loads per unit length (module docstring) are polynomials in
    the modal coordinates q, q' and in the trigonometric functions of the
    control pitch theta_c, so their generalized forces over the structural
    grid (trapezoidal weights ``dr``, m) reduce to fixed arrays. Per Omega^2
    (the accelerations q'' are d^2/dpsi^2), the structural part of q''_k is

        P_k + cos(theta_c) G^c_k - sin(theta_c) G^s_k
        - a (cos(theta_c) H^c_k - sin(theta_c) H^s_k + I_k)
        - (sin(2 theta_c) D^c_k + cos(2 theta_c) D^s_k) / 2
        + 2 sum_l M_kl q'_l + 2 sum_nl T_knl q_n q'_l,

    with a = theta_c'' / Omega^2 (rad), P the precone centrifugal load, G
    and H the centre-of-mass offset loads (centrifugal and pitch inertia),
    D the propeller moment and I the polar inertia of the pitch motion
    (pretwist theta_tw: G^c uses cos theta_tw, G^s sin theta_tw, D^c
    cos 2 theta_tw, D^s sin 2 theta_tw), M the Coriolis loads linear in
    the velocities (precone, lag-axial) and T the bilinear ones (flap
    slope times lag velocity, and the flap foreshortening, whose in-plane
    Coriolis load at r is 2 m Omega integral_0^r w' w'_dot dr, integrated
    with the trapezoidal rule on the grid ``r``).

    Parameters
    ----------
    modal : ModalModel
        The integrated modes (shapes w, w', v, u, phi on the grid ``r``).
    r, dr : (n_s,) arrays
        Structural stations and their trapezoidal weights, m.
    mass, eg, ip, dI : (n_s,) arrays
        Mass per length (kg/m), centre-of-mass offset ahead of the elastic
        axis (m), polar mass inertia and I_lag - I_flap per length (kg m).
    twist : (n_s,) array
        Pretwist, rad.
    precone : float
        Precone, rad.

    Returns
    -------
    ModalOperators
        With the damping 2 zeta nu and stiffness nu^2 of the modes.
    """
    sb, cb = math.sin(precone), math.cos(precone)
    w, dw, v, u, phi = modal.w, modal.dw, modal.v, modal.u, modal.phi
    nu = modal.omega / modal.rotor_speed
    wm = dr * mass
    ct, st = np.cos(twist), np.sin(twist)
    pre = -r * sb * cb
    g_load = wm * eg * v + dr * eg * mass * pre * phi
    matrix = (np.einsum("j,kj,lj->kl", wm, -sb * w, v) + np.einsum("j,kj,lj->kl", wm, v, sb * w)
              - np.einsum("j,kj,lj->kl", wm, v, u) + np.einsum("j,kj,lj->kl", wm, cb * u, v))
    slopes = dw[:, None, :] * dw[None, :, :]
    fore = np.zeros_like(slopes)
    fore[..., 1:] = np.cumsum(0.5 * (slopes[..., 1:] + slopes[..., :-1]) * np.diff(r), axis=-1)
    tensor = (np.einsum("j,kj,lj,nj->knl", wm, -w, v, dw)
              + np.einsum("j,kj,nlj->knl", wm, v, fore))
    c = np.ascontiguousarray
    return ModalOperators(
        damping=c(2.0 * modal.damping * nu),
        stiffness=c(nu**2),
        precone=c((wm * pre * w).sum(axis=1)),
        cg_cos=c((ct * g_load).sum(axis=1)),
        cg_sin=c((st * g_load).sum(axis=1)),
        pitch_cos=c((ct * wm * eg * w).sum(axis=1)),
        pitch_sin=c((st * wm * eg * w).sum(axis=1)),
        polar=c((dr * ip * phi).sum(axis=1)),
        propeller_cos=c((dr * dI * np.cos(2.0 * twist) * phi).sum(axis=1)),
        propeller_sin=c((dr * dI * np.sin(2.0 * twist) * phi).sum(axis=1)),
        coriolis=c(matrix),
        coriolis_bilinear=c(tensor),
    )


def flap_coverage(r_a: np.ndarray, dr_a: np.ndarray, root: float, center: float,
                  span: float) -> np.ndarray:
    """Fraction of each aerodynamic station's strip covered by the flap.

    The strips tile the lifting span in station order, station i covering
    [root + sum_{j<i} dr_j, root + sum_{j<=i} dr_j] (/R). The flap increments
    are linear in the deflection (docs/aerodynamics.md), so a station
    passing the deflection times its covered fraction carries the flap load
    of the covered part: the integrated flap lift is that of a flap of the
    exact span however coarse the stations.
    """
    upper = root + np.cumsum(dr_a)
    lower = upper - dr_a
    lo, hi = center - 0.5 * span, center + 0.5 * span
    overlap = np.clip(np.minimum(upper, hi) - np.maximum(lower, lo), 0.0, None)
    return overlap / dr_a


def with_flap(setup: RotorSetup, u) -> RotorSetup:
    """``setup`` with the flap deflected by the harmonics ``u`` (rad, Eq. 13; None: no flap).

    With a flap the blade carries the flap mass (its inertial loads,
    :func:`simulator.rotor.kernels.flap_inertial_loads`) even at u = 0; None
    is the blade without flap.
    """
    return replace(setup, flap_u=None if u is None else np.asarray(u, dtype=float))


def flap_shapes(setup: RotorSetup) -> np.ndarray:
    """Modal normal displacement of the flap's centre of mass, w_k - flap_arm phi_k, (n_m, n_a)."""
    return np.ascontiguousarray(setup.w_a - setup.flap_arm[None, :] * setup.phi_a)


def flap_mass_matrix(setup: RotorSetup) -> np.ndarray:
    """Added modal mass of the flap, M_f[k, l] = int m_f s_k s_l dr, s = :func:`flap_shapes`."""
    s = flap_shapes(setup)
    m = setup.flap_mass * setup.flap_coverage * setup.dr_a * setup.radius
    return (s * m[None, :]) @ s.T


def with_inflow_table(setup: RotorSetup, table: np.ndarray) -> RotorSetup:
    """``setup`` with its induced inflow read from ``table`` (the free-wake seam).

    Parameters
    ----------
    setup : RotorSetup
    table : (steps_per_rev, n_a) array
        lambda_i (per Omega R, positive down) of a blade at the azimuths
        psi_j = 2 pi j / steps_per_rev (rows) and the stations ``r_a``
        (columns); see :mod:`simulator.inflow.table`.

    Returns
    -------
    RotorSetup
        With a :class:`simulator.inflow.TabulatedInflow` (no inflow states:
        a state vector of a setup with another inflow model does not fit).
    """
    table = np.asarray(table, dtype=float)
    if table.shape != (setup.steps_per_rev, setup.r_a.size):
        raise ValueError(f"the inflow table is ({setup.steps_per_rev}, {setup.r_a.size}) "
                         f"over the azimuth steps and stations, not {table.shape}")
    return replace(setup, inflow=TabulatedInflow(setup.n_blades, setup.r_a, table))


def state_size(setup: RotorSetup) -> int:
    """Length of the state vector [q, q', aerodynamic states, inflow states]."""
    return setup.layout.size


def pitch_inputs(setup: RotorSetup, controls: Controls) -> PitchInputs:
    """The kernels' :class:`~simulator.rotor.kernels.PitchInputs` of ``controls``."""
    return PitchInputs(
        theta0=float(controls.theta0), theta1c=float(controls.theta1c),
        theta1s=float(controls.theta1s), mu_x=float(setup.mu * math.cos(controls.alpha_shaft)),
        lambda_free=float(setup.mu * math.sin(controls.alpha_shaft)),
    )


def initial_state(setup: RotorSetup, CT: float, controls: Controls) -> np.ndarray:
    """Undeflected blades, zero aerodynamic states, the inflow model's steady start.

    Returns
    -------
    (n_y,) array
        The state vector [q, q', aerodynamic states, inflow states].
    """
    L = setup.layout
    mu_x = setup.mu * math.cos(controls.alpha_shaft)
    lam_free = setup.mu * math.sin(controls.alpha_shaft)
    lam_total = momentum_inflow(CT, mu_x, lam_free)[1]
    y = np.zeros(L.size)
    y[L.inflow:] = setup.inflow.initial_states(CT, mu_x, lam_total)
    return y
