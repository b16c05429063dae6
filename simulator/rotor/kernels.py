"""The compiled rotor kernels: one rate function and one Runge-Kutta march for every model.

:func:`rotor_rates` is d y / d psi of the whole rotor state (the equations
of :mod:`simulator.rotor.setup`'s module docstring): the inflow at the
stations (:func:`simulator.inflow.kernel.velocity`), the section kinematics,
the section aerodynamics (:func:`simulator.aero.section.section_rates`), the
generalized forces of the aerodynamic and structural loads, the flap's
inertial loads, and the inflow state rates (:func:`simulator.inflow.kernel.rates`).
:func:`march` integrates it with the classical fourth-order Runge-Kutta
scheme and records the section quantities at the start of every step. The
inflow model is data (:class:`simulator.inflow.interface.InflowKernel`), so
one compiled path serves every model.

Everything crossing the kernel boundary is a named record (typing
NamedTuple, which numba compiles to a struct with no cost per access; the
layouts are declared here once):

- :class:`StateLayout`: where q, q', the aerodynamic and the inflow states
  sit in the state vector y;
- :class:`RotorKernel`: the constants of one design (:class:`RotorConstants`,
  :class:`AeroStations`, :class:`ModalOperators`, :class:`FlapKernel`, the
  section model), built by :func:`simulator.rotor.setup.build_setup`;
- :class:`PitchInputs`: the trim controls of one march;
- :class:`Kinematics`, :class:`SectionLoads`, :class:`Workspace`: the
  quantities of one rate evaluation, (n_b, n_a) arrays;
- :class:`SectionHistory`: the recorded steps of one march.

Apparent mass: the accelerations in the kinematics are those of the
previous rate evaluation (``Workspace.acc``); a march starts by evaluating
the rates twice at its first state, so that its result depends on that
state alone.
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from simulator.aero import section as section_aero
from simulator.aero.tables import wrap_angle
from simulator.inflow import kernel as inflow_kernel

#: A state beyond this size (modal coordinates, sqrt(kg) m) has diverged.
DIVERGENCE = 1e3


class StateLayout(NamedTuple):
    """The state vector y = [q, q', aerodynamic states, inflow states] (offsets into y).

    q and q' are (n_b, n_m) blade-major, the aerodynamic states (n_b n_a, n_x)
    section-major (blade b's stations at rows b n_a ... (b + 1) n_a - 1), the
    inflow states (n_i,).
    """

    n_blades: int
    n_modes: int
    n_stations: int
    n_aero: int
    n_inflow: int
    q: int
    p: int
    aero: int
    inflow: int
    size: int


def state_layout(n_blades: int, n_modes: int, n_stations: int, n_aero: int,
                 n_inflow: int) -> StateLayout:
    """The :class:`StateLayout` of these sizes (n_aero aerodynamic states per section)."""
    nq = n_blades * n_modes
    aero = 2 * nq
    inflow = aero + n_blades * n_stations * n_aero
    return StateLayout(n_blades, n_modes, n_stations, n_aero, n_inflow, 0, nq, aero, inflow,
                       inflow + n_inflow)


class RotorConstants(NamedTuple):
    """Scalars of the rotor and the air (SI)."""

    omega: float
    radius: float
    rho: float
    chord: float
    sound_speed: float
    sin_precone: float
    cos_precone: float


class AeroStations(NamedTuple):
    """The aerodynamic stations and the mode shapes there.

    ``r`` r/R and ``dr`` the quadrature weights (r/R), (n_a,); ``twist`` the
    pretwist (rad) and ``ac_offset`` the aerodynamic centre ahead of the
    elastic axis (m), (n_a,); ``w``, ``dw``, ``v``, ``dv``, ``phi`` the
    modal flap and lag displacements (m), slopes and twist (rad) per unit
    modal coordinate, (n_m, n_a); ``semi_chord`` (n_b n_a,), m.
    """

    r: np.ndarray
    dr: np.ndarray
    twist: np.ndarray
    ac_offset: np.ndarray
    w: np.ndarray
    dw: np.ndarray
    v: np.ndarray
    dv: np.ndarray
    phi: np.ndarray
    semi_chord: np.ndarray


class ModalOperators(NamedTuple):
    """The modal equations' coefficients (:func:`simulator.rotor.setup.structural_operators`).

    ``damping`` 2 zeta_k nu_k and ``stiffness`` nu_k^2, (n_m,); the structural
    generalized forces per Omega^2: ``precone`` P, ``cg_cos`` G^c, ``cg_sin``
    G^s, ``pitch_cos`` H^c, ``pitch_sin`` H^s, ``polar`` I, ``propeller_cos``
    D^c, ``propeller_sin`` D^s (n_m,); ``coriolis`` M (n_m, n_m) and
    ``coriolis_bilinear`` T (n_m, n_m, n_m).
    """

    damping: np.ndarray
    stiffness: np.ndarray
    precone: np.ndarray
    cg_cos: np.ndarray
    cg_sin: np.ndarray
    pitch_cos: np.ndarray
    pitch_sin: np.ndarray
    polar: np.ndarray
    propeller_cos: np.ndarray
    propeller_sin: np.ndarray
    coriolis: np.ndarray
    coriolis_bilinear: np.ndarray


class FlapKernel(NamedTuple):
    """The trailing-edge flap (:func:`simulator.rotor.setup.with_flap`).

    ``deflected``: the blade carries the flap and its motion (else every
    other field is unused); ``massive``: it has mass (its inertial loads are
    computed); ``u`` the harmonic amplitudes (rad) of ``harmonics`` (Eq. 13);
    ``coverage`` the covered fraction of each station's strip; ``mass`` per
    span (kg/m); ``cg_aft_of_hinge`` e (m); ``arm`` a, its centre of mass
    aft of the elastic axis (m), (n_a,); ``shapes`` w_k - a phi_k (n_m, n_a);
    ``mass_inverse`` (I + M_f)^-1 (n_m, n_m).
    """

    deflected: bool
    massive: bool
    u: np.ndarray
    harmonics: np.ndarray
    coverage: np.ndarray
    mass: float
    cg_aft_of_hinge: float
    arm: np.ndarray
    shapes: np.ndarray
    mass_inverse: np.ndarray


class RotorKernel(NamedTuple):
    """Everything constant in the rotor kernel for one design."""

    constants: RotorConstants
    stations: AeroStations
    modes: ModalOperators
    flap: FlapKernel
    section: section_aero.SectionModel


class PitchInputs(NamedTuple):
    """The trim controls as the kernel takes them (rad, per Omega R).

    Blade pitch theta_0 + theta_1c cos psi + theta_1s sin psi; ``mu_x`` and
    ``lambda_free`` the free stream along and through the disk.
    """

    theta0: float
    theta1c: float
    theta1s: float
    mu_x: float
    lambda_free: float


class Kinematics(NamedTuple):
    """Section kinematics of every blade, (n_b, n_a) each.

    ``V`` (m/s), ``V_dot`` (m/s^2), ``alpha`` and ``inflow_angle`` (rad) with
    the inflow angle's cosine and sine ``inflow_cos`` = U_T / U, ``inflow_sin``
    = U_P / U, ``alpha_dot``, ``pitch_rate`` (rad/s), ``pitch_acc`` (rad/s^2),
    ``mach``, ``w``, ``v`` (m) and the slopes ``dw``, ``dv`` at the stations.
    """

    V: np.ndarray
    V_dot: np.ndarray
    alpha: np.ndarray
    alpha_dot: np.ndarray
    pitch_rate: np.ndarray
    pitch_acc: np.ndarray
    mach: np.ndarray
    inflow_angle: np.ndarray
    inflow_cos: np.ndarray
    inflow_sin: np.ndarray
    w: np.ndarray
    v: np.ndarray
    dw: np.ndarray
    dv: np.ndarray


class SectionLoads(NamedTuple):
    """Section loads of every blade, (n_b, n_a) each.

    ``fz``, ``fy`` (N/m) normal to the blade (up) and in-plane (lead), ``mx``
    (N m/m) about the elastic axis: the loads on the blade, aerodynamic plus
    the flap's inertial ones; ``normal`` the aerodynamic part of ``fz`` (the
    load on the inflow); ``lift`` the aerodynamic lift per span (N/m, normal
    to the local velocity: the bound circulation is lift / (rho V)).
    """

    fz: np.ndarray
    fy: np.ndarray
    mx: np.ndarray
    normal: np.ndarray
    lift: np.ndarray


class Workspace(NamedTuple):
    """The arrays of one rate evaluation (:func:`rotor_rates` fills them)."""

    psi_b: np.ndarray
    lam_i: np.ndarray
    kin: Kinematics
    coefficients: section_aero.SectionOutput
    flow: section_aero.SectionFlow
    loads: SectionLoads
    blade_lift: np.ndarray
    acc: np.ndarray
    flap_motion: np.ndarray
    inflow_rates: np.ndarray
    dy: np.ndarray
    modal_force: np.ndarray


class SectionHistory(NamedTuple):
    """The recorded steps of one march: (n, n_b, n_a) section arrays unless noted.

    ``q``, ``p`` (n, n_b, n_m) the modal coordinates and their rates d/dpsi;
    the :class:`Kinematics` fields ``alpha``, ``mach``, ``velocity`` (V), ``w``,
    ``v``, ``dw``, ``dv``; the coefficients ``cl``, ``cd``, ``cm``; the
    :class:`SectionLoads` ``fz``, ``fy``, ``mx``, ``lift``; the induced inflow
    ``lam_i``; ``aero_states`` (n, n_b n_a, n_x).
    """

    q: np.ndarray
    p: np.ndarray
    alpha: np.ndarray
    mach: np.ndarray
    velocity: np.ndarray
    w: np.ndarray
    v: np.ndarray
    dw: np.ndarray
    dv: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    fz: np.ndarray
    fy: np.ndarray
    mx: np.ndarray
    lift: np.ndarray
    lam_i: np.ndarray
    aero_states: np.ndarray


@njit(cache=True)
def _grid(nb, na):
    return np.zeros((nb, na))


@njit(cache=True)
def workspace(layout, rotor):
    """Fresh :class:`Workspace` arrays for ``layout`` (the semi-chords from ``rotor``)."""
    nb, na, nm = layout.n_blades, layout.n_stations, layout.n_modes
    n = nb * na
    kin = Kinematics(_grid(nb, na), _grid(nb, na), _grid(nb, na), _grid(nb, na), _grid(nb, na),
                     _grid(nb, na), _grid(nb, na), _grid(nb, na), _grid(nb, na), _grid(nb, na),
                     _grid(nb, na), _grid(nb, na), _grid(nb, na), _grid(nb, na))
    coefficients = section_aero.SectionOutput(np.zeros((n, layout.n_aero)), np.zeros(n),
                                              np.zeros(n), np.zeros(n))
    motion = np.zeros((3, n))
    flow = section_aero.SectionFlow(kin.V.reshape(n), kin.V_dot.reshape(n),
                                    kin.alpha.reshape(n), kin.alpha_dot.reshape(n),
                                    kin.pitch_rate.reshape(n), kin.pitch_acc.reshape(n),
                                    kin.mach.reshape(n), rotor.stations.semi_chord.copy(),
                                    motion[0], motion[1], motion[2])
    loads = SectionLoads(_grid(nb, na), _grid(nb, na), _grid(nb, na), _grid(nb, na),
                         _grid(nb, na))
    return Workspace(np.zeros(nb), _grid(nb, na), kin, coefficients, flow, loads,
                     _grid(nb, na), np.zeros((nb, nm)), np.zeros((3, nb)),
                     np.zeros(layout.n_inflow), np.zeros(layout.size), np.zeros(nm))


@njit(cache=True)
def history(layout, n):
    """An empty :class:`SectionHistory` of ``n`` steps for ``layout``."""
    nb, na, nm = layout.n_blades, layout.n_stations, layout.n_modes
    shape = (n, nb, na)
    return SectionHistory(
        np.zeros((n, nb, nm)), np.zeros((n, nb, nm)), np.zeros(shape), np.zeros(shape),
        np.zeros(shape), np.zeros(shape), np.zeros(shape), np.zeros(shape), np.zeros(shape),
        np.zeros(shape), np.zeros(shape), np.zeros(shape), np.zeros(shape), np.zeros(shape),
        np.zeros(shape), np.zeros(shape), np.zeros(shape),
        np.zeros((n, nb * na, layout.n_aero)),
    )


@njit(cache=True)
def kinematics(q, p, acc, lam_i, psi_b, pitch, rotor, kin):
    """Section velocities, angle of attack and their rates into ``kin``.

    Velocities per Omega R (module docstring of :mod:`simulator.rotor.setup`):
    U_T = r + mu_x sin psi + v_dot, U_P = lambda_free + lambda_i + w_dot +
    mu_x cos psi (beta_p + w'); alpha = theta - atan2(U_P, U_T). ``acc`` are
    the modal accelerations d^2 q / dpsi^2 of the previous evaluation.
    """
    c, st = rotor.constants, rotor.stations
    Om, R = c.omega, c.radius
    r, twist = st.r, st.twist
    W, dW, Vs, dV, Phi = st.w, st.dw, st.v, st.dv, st.phi
    V, V_dot, alpha, alpha_dot = kin.V, kin.V_dot, kin.alpha, kin.alpha_dot
    pitch_rate, pitch_acc, mach = kin.pitch_rate, kin.pitch_acc, kin.mach
    inflow_angle, inflow_cos, inflow_sin = kin.inflow_angle, kin.inflow_cos, kin.inflow_sin
    kin_w, kin_v, kin_dw, kin_dv = kin.w, kin.v, kin.dw, kin.dv
    nb, nm = q.shape
    na = r.size
    OR = Om * R
    for b in range(nb):
        cp, sp = math.cos(psi_b[b]), math.sin(psi_b[b])
        th_ctrl = pitch.theta0 + pitch.theta1c * cp + pitch.theta1s * sp
        th_ctrl_d = Om * (-pitch.theta1c * sp + pitch.theta1s * cp)
        th_ctrl_dd = -Om * Om * (pitch.theta1c * cp + pitch.theta1s * sp)
        for i in range(na):
            w = wd = wdd = dw = dwd = v = vd = vdd = dv = ph = phd = phdd = 0.0
            for k in range(nm):
                w += q[b, k] * W[k, i]
                wd += p[b, k] * W[k, i]
                wdd += acc[b, k] * W[k, i]
                dw += q[b, k] * dW[k, i]
                dwd += p[b, k] * dW[k, i]
                v += q[b, k] * Vs[k, i]
                vd += p[b, k] * Vs[k, i]
                vdd += acc[b, k] * Vs[k, i]
                dv += q[b, k] * dV[k, i]
                ph += q[b, k] * Phi[k, i]
                phd += p[b, k] * Phi[k, i]
                phdd += acc[b, k] * Phi[k, i]
            wd *= Om
            dwd *= Om
            vd *= Om
            phd *= Om
            wdd *= Om * Om
            vdd *= Om * Om
            theta = th_ctrl + twist[i] + ph
            theta_d = th_ctrl_d + phd
            theta_dd = th_ctrl_dd + phdd * Om * Om
            slope = c.sin_precone + dw
            UT = r[i] + pitch.mu_x * sp + vd / OR
            UP = pitch.lambda_free + lam_i[b, i] + wd / OR + pitch.mu_x * cp * slope
            UT_d = Om * pitch.mu_x * cp + vdd / OR
            UP_d = wdd / OR + pitch.mu_x * (cp * dwd - Om * sp * slope)
            U2 = UT * UT + UP * UP
            Un = math.sqrt(U2)
            phi_in = math.atan2(UP, UT)
            V[b, i] = Un * OR
            V_dot[b, i] = OR * (UT * UT_d + UP * UP_d) / Un
            alpha[b, i] = wrap_angle(theta - phi_in)
            alpha_dot[b, i] = theta_d - (UP_d * UT - UP * UT_d) / U2
            pitch_rate[b, i] = theta_d
            pitch_acc[b, i] = theta_dd
            mach[b, i] = Un * OR / c.sound_speed
            inflow_angle[b, i] = phi_in
            inflow_cos[b, i] = UT / Un
            inflow_sin[b, i] = UP / Un
            kin_w[b, i] = w
            kin_v[b, i] = v
            kin_dw[b, i] = dw
            kin_dv[b, i] = dv


@njit(cache=True)
def generalized_forces(q, p, psi_b, pitch, rotor, kin, coefficients, loads, acc, Q):
    """Aerodynamic section loads into ``loads`` and the modal accelerations q'' into ``acc``.

    q''_k = Q_k / Omega^2 + (structural part of :func:`simulator.rotor.setup.structural_operators`)
    - 2 zeta_k nu_k q'_k - nu_k^2 q_k, Q_k the generalized force of the
    aerodynamic loads (the pitching moment moved from the quarter chord to
    the elastic axis with the aerodynamic-centre offset). ``Q`` (n_m,) is
    scratch space.
    """
    c, st, m = rotor.constants, rotor.stations, rotor.modes
    Om, R, rho, chord = c.omega, c.radius, c.rho, c.chord
    W, Vs, Phi, dr, ac_offset = st.w, st.v, st.phi, st.dr, st.ac_offset
    V, alpha, inflow_cos, inflow_sin = kin.V, kin.alpha, kin.inflow_cos, kin.inflow_sin
    cl, cd, cm = coefficients.cl, coefficients.cd, coefficients.cm
    load_fz, load_fy, load_mx = loads.fz, loads.fy, loads.mx
    load_normal, load_lift = loads.normal, loads.lift
    precone, cg_cos, cg_sin = m.precone, m.cg_cos, m.cg_sin
    pitch_cos, pitch_sin, polar = m.pitch_cos, m.pitch_sin, m.polar
    propeller_cos, propeller_sin = m.propeller_cos, m.propeller_sin
    coriolis, coriolis_bilinear = m.coriolis, m.coriolis_bilinear
    damping, stiffness = m.damping, m.stiffness
    nb, nm = q.shape
    na = dr.size
    for b in range(nb):
        Q[:] = 0.0
        for i in range(na):
            j = b * na + i
            qdyn = 0.5 * rho * V[b, i] ** 2 * chord
            lift = qdyn * cl[j]
            drag = qdyn * cd[j]
            cs, sn = inflow_cos[b, i], inflow_sin[b, i]
            fz = lift * cs - drag * sn
            fy = -(drag * cs + lift * sn)
            mx = (qdyn * chord * cm[j]
                  + ac_offset[i] * (lift * math.cos(alpha[b, i]) + drag * math.sin(alpha[b, i])))
            load_fz[b, i] = fz
            load_normal[b, i] = fz
            load_fy[b, i] = fy
            load_mx[b, i] = mx
            load_lift[b, i] = lift
            wq = dr[i] * R
            for k in range(nm):
                Q[k] += wq * (fz * W[k, i] + fy * Vs[k, i] + mx * Phi[k, i])
        cp, sp = math.cos(psi_b[b]), math.sin(psi_b[b])
        th_ctrl = pitch.theta0 + pitch.theta1c * cp + pitch.theta1s * sp
        a = -(pitch.theta1c * cp + pitch.theta1s * sp)
        c1, s1 = math.cos(th_ctrl), math.sin(th_ctrl)
        c2, s2 = math.cos(2.0 * th_ctrl), math.sin(2.0 * th_ctrl)
        for k in range(nm):
            struct = (precone[k] + c1 * cg_cos[k] - s1 * cg_sin[k]
                      - a * (c1 * pitch_cos[k] - s1 * pitch_sin[k] + polar[k])
                      - 0.5 * (s2 * propeller_cos[k] + c2 * propeller_sin[k]))
            for l in range(nm):
                pq = coriolis[k, l]
                for n in range(nm):
                    pq += coriolis_bilinear[k, n, l] * q[b, n]
                struct += 2.0 * pq * p[b, l]
            acc[b, k] = (Q[k] / (Om * Om) + struct - damping[k] * p[b, k]
                         - stiffness[k] * q[b, k])


@njit(cache=True)
def flap_kinematics(u, harmonics, omega, psi_b, motion):
    """Flap deflection of every blade and its rates into ``motion`` (3, n_b): rad, rad/s, rad/s^2.

    delta_f(psi) = sum_N delta_Nc cos N psi + delta_Ns sin N psi (paper Eq. 13),
    psi the blade's azimuth, ``u`` the amplitudes (rad), ``harmonics`` the
    N (int array); d/dt = ``omega`` d/dpsi.
    """
    motion[:, :] = 0.0
    for b in range(psi_b.size):
        for i in range(harmonics.size):
            w = harmonics[i] * omega
            c, s = math.cos(harmonics[i] * psi_b[b]), math.sin(harmonics[i] * psi_b[b])
            uc, us = u[2 * i], u[2 * i + 1]
            motion[0, b] += uc * c + us * s
            motion[1, b] += w * (-uc * s + us * c)
            motion[2, b] -= w * w * (uc * c + us * s)


@njit(cache=True)
def flap_inertial_loads(acc, kin, motion, pitch, psi_b, rotor, loads, forced):
    """Inertial loads of the flap mass: adds to ``loads.fz``, ``loads.mx`` and corrects ``acc``.

    The flap is a line mass m_f (kg/m, in addition to the blade's) whose
    centre of mass lies ``a`` aft of the elastic axis and ``e`` aft of the
    hinge. Its height above the preconed blade axis is
    z = w - a theta - e delta (small angles), so its absolute normal
    acceleration is w'' - a theta'' - e delta'' plus the precone centrifugal
    term Omega^2 r sin beta_p cos beta_p (as for the blade's own mass):
    f_z = -m_f (that), reacting the blade's flapping and pitching and the
    flap's angular acceleration. The moment about the elastic axis is that
    of f_z (-a f_z) plus the propeller moment of the offset mass,
    -m_f Omega^2 y z with y = -a, z = -(a theta + e delta). The in-plane
    component of its centrifugal force (a steady lag load of the chordwise
    offset, no torque about the shaft) and its centrifugal stiffening are
    neglected (m_f is a few percent of the local blade mass).

    The part of f_z proportional to the modal accelerations is the added
    modal mass M_f (:func:`simulator.rotor.setup.flap_mass_matrix`), treated
    implicitly: q'' = (I + M_f)^-1 (``acc`` + Q_f / Omega^2), ``acc`` the
    accelerations without the flap mass and Q_f the generalized force of
    the rest of the flap loads (control pitch, flap acceleration, precone,
    propeller moment). ``motion`` is the flap motion of
    :func:`flap_kinematics`; the loads are scaled by the strip coverage.
    ``forced`` (n_m,) is scratch space.
    """
    c, st, f = rotor.constants, rotor.stations, rotor.flap
    Om, R = c.omega, c.radius
    sb, cb = c.sin_precone, c.cos_precone
    m_f, e = f.mass, f.cg_aft_of_hinge
    r, dr, W, Phi = st.r, st.dr, st.w, st.phi
    coverage, arms, shapes, mass_inverse = f.coverage, f.arm, f.shapes, f.mass_inverse
    alpha, inflow_angle, fz, mx = kin.alpha, kin.inflow_angle, loads.fz, loads.mx
    nb, nm = acc.shape
    na = r.size
    for b in range(nb):
        delta, delta_ddot = motion[0, b], motion[2, b]
        theta_ctrl_dd = -Om * Om * (pitch.theta1c * math.cos(psi_b[b])
                                    + pitch.theta1s * math.sin(psi_b[b]))
        for k in range(nm):
            forced[k] = acc[b, k]
        for i in range(na):
            cover = coverage[i]
            if cover == 0.0:
                continue
            arm = arms[i]
            m = m_f * cover
            theta = alpha[b, i] + inflow_angle[b, i]
            force = -m * (-arm * theta_ctrl_dd - e * cover * delta_ddot
                          + Om * Om * r[i] * R * sb * cb)
            mom = -arm * force - m * Om * Om * arm * (arm * theta + e * cover * delta)
            fz[b, i] += force
            mx[b, i] += mom
            wq = dr[i] * R
            for k in range(nm):
                forced[k] += wq * (force * W[k, i] + mom * Phi[k, i]) / (Om * Om)
        for k in range(nm):
            acc[b, k] = 0.0
            for j in range(nm):
                acc[b, k] += mass_inverse[k, j] * forced[j]
        for i in range(na):
            cover = coverage[i]
            if cover == 0.0:
                continue
            s = 0.0
            for k in range(nm):
                s += acc[b, k] * shapes[k, i]
            force = -m_f * cover * Om * Om * s
            fz[b, i] += force
            mx[b, i] -= arms[i] * force


@njit(cache=True)
def rotor_rates(psi, y, rotor, pitch, inflow, layout, work):
    """d y / d psi of the whole rotor state into ``work.dy`` (and every section quantity).

    Parameters
    ----------
    psi : float
        Azimuth of blade 1, rad (blade b at psi + 2 pi b / n_b).
    y : (n_y,) array
        The state (:class:`StateLayout`).
    rotor : RotorKernel
    pitch : PitchInputs
    inflow : simulator.inflow.interface.InflowKernel
    layout : StateLayout
    work : Workspace
        ``work.acc`` holds the accelerations of the previous evaluation on
        entry and the new ones on return.
    """
    L = layout
    nb, nm, na = L.n_blades, L.n_modes, L.n_stations
    c, st = rotor.constants, rotor.stations
    q = y[L.q:L.p].reshape((nb, nm))
    p = y[L.p:L.aero].reshape((nb, nm))
    xa = y[L.aero:L.inflow].reshape((nb * na, L.n_aero))
    lam = y[L.inflow:L.size]
    psi_b, acc, blade_lift, inflow_rates = work.psi_b, work.acc, work.blade_lift, work.inflow_rates
    for b in range(nb):
        psi_b[b] = psi + 2.0 * math.pi * b / nb
    inflow_kernel.velocity(inflow, lam, st.r, psi_b, work.lam_i)
    kinematics(q, p, acc, work.lam_i, psi_b, pitch, rotor, work.kin)
    flap = rotor.flap
    if flap.deflected:
        motion, coverage = work.flap_motion, flap.coverage
        delta, delta_dot, delta_ddot = work.flow.delta, work.flow.delta_dot, work.flow.delta_ddot
        flap_kinematics(flap.u, flap.harmonics, c.omega, psi_b, motion)
        for b in range(nb):
            for i in range(na):
                delta[b * na + i] = coverage[i] * motion[0, b]
                delta_dot[b * na + i] = coverage[i] * motion[1, b]
                delta_ddot[b * na + i] = coverage[i] * motion[2, b]
    section_aero.section_rates(xa, work.flow, rotor.section, work.coefficients)
    generalized_forces(q, p, psi_b, pitch, rotor, work.kin, work.coefficients, work.loads,
                       acc, work.modal_force)
    if flap.deflected and flap.massive:
        flap_inertial_loads(acc, work.kin, work.flap_motion, pitch, psi_b, rotor,
                            work.loads, work.modal_force)
    lift_unit = c.rho * (c.omega * c.radius) ** 2 * c.radius
    normal = work.loads.normal
    for b in range(nb):
        for i in range(na):
            blade_lift[b, i] = normal[b, i] / lift_unit
    lam_total = pitch.lambda_free + inflow_kernel.mean_inflow(inflow, lam)
    inflow_kernel.rates(inflow, lam, blade_lift, st.r, st.dr, psi_b, pitch.mu_x,
                        lam_total, inflow_rates)
    dy = work.dy
    for b in range(nb):
        for k in range(nm):
            dy[L.q + b * nm + k] = p[b, k]
            dy[L.p + b * nm + k] = acc[b, k]
    xdot = work.coefficients.xdot
    for j in range(nb * na):
        for k in range(L.n_aero):
            dy[L.aero + j * L.n_aero + k] = xdot[j, k] / c.omega
    for k in range(L.n_inflow):
        dy[L.inflow + k] = inflow_rates[k]


@njit(cache=True)
def _store(dst, i, src):
    """dst[i] = src for a 2-D ``src`` (a plain loop: no broadcasting code to compile)."""
    for b in range(src.shape[0]):
        for j in range(src.shape[1]):
            dst[i, b, j] = src[b, j]


@njit(cache=True)
def _record(i, y, layout, work, out):
    L = layout
    nb, nm, na = L.n_blades, L.n_modes, L.n_stations
    _store(out.q, i, y[L.q:L.p].reshape((nb, nm)))
    _store(out.p, i, y[L.p:L.aero].reshape((nb, nm)))
    _store(out.aero_states, i, y[L.aero:L.inflow].reshape((nb * na, L.n_aero)))
    k, co, lo = work.kin, work.coefficients, work.loads
    _store(out.alpha, i, k.alpha)
    _store(out.mach, i, k.mach)
    _store(out.velocity, i, k.V)
    _store(out.w, i, k.w)
    _store(out.v, i, k.v)
    _store(out.dw, i, k.dw)
    _store(out.dv, i, k.dv)
    _store(out.cl, i, co.cl.reshape((nb, na)))
    _store(out.cd, i, co.cd.reshape((nb, na)))
    _store(out.cm, i, co.cm.reshape((nb, na)))
    _store(out.fz, i, lo.fz)
    _store(out.fy, i, lo.fy)
    _store(out.mx, i, lo.mx)
    _store(out.lift, i, lo.lift)
    _store(out.lam_i, i, work.lam_i)


@njit(cache=True)
def march(y0, n_steps, steps_per_rev, substeps, rotor, pitch, inflow, layout):
    """Integrate ``n_steps`` azimuth steps of 2 pi / ``steps_per_rev`` from ``y0`` at psi = 0.

    Classical fourth-order Runge-Kutta, each step split into ``substeps``
    equal sub-steps; the section quantities are recorded at the start of
    every step.

    Returns
    -------
    y : (n_y,) array
        The state after the last step taken.
    record : SectionHistory
        The ``n_steps`` recorded steps.
    done : int
        Steps taken: ``n_steps``, or the step after which the state
        diverged (non-finite or beyond :data:`DIVERGENCE`).
    """
    h = 2.0 * math.pi / steps_per_rev
    hs = h / substeps
    work = workspace(layout, rotor)
    dy = work.dy
    record = history(layout, n_steps)
    n_y = y0.size
    y = y0.copy()
    stage = np.empty(n_y)
    total = np.empty(n_y)
    rotor_rates(0.0, y, rotor, pitch, inflow, layout, work)
    for i in range(n_steps):
        psi = i * h
        for j in range(substeps):
            t = psi + j * hs
            rotor_rates(t, y, rotor, pitch, inflow, layout, work)
            if j == 0:
                _record(i, y, layout, work, record)
            for k in range(n_y):
                total[k] = dy[k]
                stage[k] = y[k] + 0.5 * hs * dy[k]
            rotor_rates(t + 0.5 * hs, stage, rotor, pitch, inflow, layout, work)
            for k in range(n_y):
                total[k] += 2.0 * dy[k]
                stage[k] = y[k] + 0.5 * hs * dy[k]
            rotor_rates(t + 0.5 * hs, stage, rotor, pitch, inflow, layout, work)
            for k in range(n_y):
                total[k] += 2.0 * dy[k]
                stage[k] = y[k] + hs * dy[k]
            rotor_rates(t + hs, stage, rotor, pitch, inflow, layout, work)
            for k in range(n_y):
                y[k] += (hs / 6.0) * (total[k] + dy[k])
        big = 0.0
        for k in range(n_y):
            if not math.isfinite(y[k]):
                return y, record, i
            big = max(big, abs(y[k]))
        if big > DIVERGENCE:
            return y, record, i
    return y, record, n_steps
