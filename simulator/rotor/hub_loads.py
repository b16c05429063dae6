"""Hub loads: distributed inertial and aerodynamic loads summed at the hub.

Force summation (Johnson, *Helicopter Theory*, 1980, sec. 11.7.1; the
procedure of Friedmann's response codes described in Glaz, Friedmann & Liu,
AIAA 2008-2178, sec. II.C): the loads per unit length acting on one blade,
aerodynamic (lift, drag and pitching moment of each section, turned with the
local flap and lag slopes) and inertial (-m times the absolute acceleration of
the section's centre of mass, the torsional inertia and the propeller
moment), are integrated over the span in the rotating hub frame to give the
root shears and moments at the rotation centre. They are turned to the
hub-fixed non-rotating frame and summed over the N_b identical blades, blade
k taking the periodic response of blade 1 shifted by 2 pi k / N_b; only the
harmonics p N_b survive.

Frames: rotating hub frame X radial (in the plane of rotation), Y in the
direction of rotation, Z up along the shaft; the blade is preconed by beta_p
about -Y. Hub-fixed frame x aft (psi = 0), y starboard (psi = 90 deg, the
advancing side), z up. Moments are about the hub centre; M_z is the yawing
moment of the blades on the hub (negative: the rotor's drag torque).

The N_b/rev amplitudes are non-dimensionalized as in the paper's code
(Glaz et al. 2008, Fig. 6): forces by m_0 Omega^2 R^2 and moments by
m_0 Omega^2 R^3, m_0 = 5.57 kg/m. J_V is the paper's Eq. 1 with
K_S = K_M = 1 and J_P its Eq. 2, the mean power to drive the rotor.
"""

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from simulator.rotor.march import Revolution
from simulator.rotor.setup import Controls, RotorSetup
from simulator.structure.blade import M0

LOAD_NAMES = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")


def _axes(precone: float):
    cb, sb = math.cos(precone), math.sin(precone)
    x_p = np.array([cb, 0.0, sb])
    y_p = np.array([0.0, 1.0, 0.0])
    z_p = np.array([-sb, 0.0, cb])
    return x_p, y_p, z_p


def aero_root_loads(setup: RotorSetup, fz, fy, mx, w, v, dw, dv) -> np.ndarray:
    """Root loads of the aerodynamic loads in the rotating hub frame.

    Parameters
    ----------
    setup : RotorSetup
        Stations, precone, radius.
    fz, fy, mx : array (..., n_a)
        Section force normal to the blade (up), in-plane force (lead) per unit
        length (N/m) and pitching moment about the elastic axis (N m/m).
    w, v, dw, dv : array (..., n_a)
        Flap and lag displacement (m) and slopes at the stations.

    Returns
    -------
    array (..., 6)
        F_X, F_Y, F_Z (N) and M_X, M_Y, M_Z (N m) about the rotation centre.
    """
    shape = np.shape(fz)
    n_a = shape[-1]
    flat = [np.ascontiguousarray(a, dtype=float).reshape(-1, n_a)
            for a in (fz, fy, mx, w, v, dw, dv)]
    out = np.empty((flat[0].shape[0], 6))
    _root_loads(*flat, setup.r_a * setup.radius, setup.dr_a * setup.radius,
                math.cos(setup.precone), math.sin(setup.precone), out)
    return out.reshape(shape[:-1] + (6,))


@njit(cache=True)
def _root_loads(fz, fy, mx, w, v, dw, dv, r, wq, cb, sb, out):
    """:func:`aero_root_loads` of (N, n_a) section arrays into ``out`` (N, 6).

    Force fy y_p + fz z_p - tilt x_p (tilt = fz w' + fy v') at the position
    r x_p + w z_p + v y_p, with the preconed axes x_p = (cb, 0, sb), y_p =
    (0, 1, 0), z_p = (-sb, 0, cb); moment = position x force + mx x_p;
    integrated with the quadrature weights ``wq`` (m).
    """
    for j in range(fz.shape[0]):
        fx_s = fy_s = fz_s = mx_s = my_s = mz_s = 0.0
        for i in range(fz.shape[1]):
            tilt = fz[j, i] * dw[j, i] + fy[j, i] * dv[j, i]
            f_x = -sb * fz[j, i] - cb * tilt
            f_y = fy[j, i]
            f_z = cb * fz[j, i] - sb * tilt
            p_x = cb * r[i] - sb * w[j, i]
            p_y = v[j, i]
            p_z = sb * r[i] + cb * w[j, i]
            fx_s += wq[i] * f_x
            fy_s += wq[i] * f_y
            fz_s += wq[i] * f_z
            mx_s += wq[i] * (p_y * f_z - p_z * f_y + cb * mx[j, i])
            my_s += wq[i] * (p_z * f_x - p_x * f_z)
            mz_s += wq[i] * (p_x * f_y - p_y * f_x + sb * mx[j, i])
        out[j, 0], out[j, 1], out[j, 2] = fx_s, fy_s, fz_s
        out[j, 3], out[j, 4], out[j, 5] = mx_s, my_s, mz_s


def to_fixed(loads: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """Rotating-frame root loads (..., 6) of a blade at azimuth ``psi`` in the hub-fixed frame."""
    c, s = np.cos(psi), np.sin(psi)
    out = np.empty_like(loads)
    for k in (0, 3):
        X, Y = loads[..., k], loads[..., k + 1]
        out[..., k] = X * c - Y * s
        out[..., k + 1] = X * s + Y * c
        out[..., k + 2] = loads[..., k + 2]
    return out


def sum_blades(rotating: np.ndarray, psi: np.ndarray, n_blades: int) -> np.ndarray:
    """Hub-fixed loads of N_b identical blades from one blade's periodic root loads.

    Parameters
    ----------
    rotating : (n, 6) array
        Root loads of blade 1 in the rotating frame at the azimuths ``psi``.
    psi : (n,) array
        Uniform azimuths over one revolution, n a multiple of ``n_blades``.
    n_blades : int

    Returns
    -------
    (n, 6) array
        Sum over the blades, blade k at psi + 2 pi k / N_b carrying the loads
        blade 1 had there.
    """
    n = psi.size
    shift = n // n_blades
    fixed = np.zeros((n, 6))
    for k in range(n_blades):
        idx = (np.arange(n) + k * shift) % n
        fixed += to_fixed(rotating[idx], psi[idx])
    return fixed


def mean_aero_hub_loads(setup: RotorSetup, rev: Revolution) -> np.ndarray:
    """Mean over the revolution of the aerodynamic hub loads of all blades, hub-fixed (6,).

    Inertial loads of a periodic motion have zero mean in the fixed frame, so
    these are the rotor's mean forces and moments for the trim.
    """
    f = {k: getattr(rev.sections, k) for k in ("fz", "fy", "mx", "w", "v", "dw", "dv")}
    loads = aero_root_loads(setup, **f)
    psi_b = rev.psi[:, None] + setup.blade_phase[None, :]
    return to_fixed(loads, psi_b).sum(axis=1).mean(axis=0)


def _spectral_derivatives(f: np.ndarray, omega: float):
    """First and second time derivatives of a periodic sampling over one revolution (axis 0)."""
    n = f.shape[0]
    k = np.fft.rfftfreq(n, 1.0 / n)
    if n % 2 == 0:
        k1 = k.copy()
        k1[-1] = 0.0
    else:
        k1 = k
    F = np.fft.rfft(f, axis=0)
    shape = (-1,) + (1,) * (f.ndim - 1)
    d1 = np.fft.irfft(1j * k1.reshape(shape) * F, n=n, axis=0) * omega
    d2 = np.fft.irfft(-(k**2).reshape(shape) * F, n=n, axis=0) * omega**2
    return d1, d2


def inertial_root_loads(setup: RotorSetup, rev: Revolution, controls: Controls) -> np.ndarray:
    """Root loads of the inertial loads of blade 1 over the revolution, rotating frame (n, 6).

    The centre of mass of each section lies ``cg_offset`` ahead of the elastic
    axis along the chord, turned by the total pitch. Its absolute
    acceleration in the rotating frame is P'' + 2 Omega x P' + Omega x
    (Omega x P), with the time derivatives of the periodic positions taken
    spectrally.
    """
    Om = setup.omega
    x_p, y_p, z_p = _axes(setup.precone)
    q = rev.q[:, 0, :]
    psi = rev.psi
    th_ctrl = (controls.theta0 + controls.theta1c * np.cos(psi)
               + controls.theta1s * np.sin(psi))[:, None]
    w, v, u, ph = q @ setup.w_s, q @ setup.v_s, q @ setup.u_s, q @ setup.phi_s
    theta = th_ctrl + setup.twist_s[None, :] + ph
    eg = setup.eg_s[None, :]
    chord_dir_y, chord_dir_z = eg * np.cos(theta), eg * np.sin(theta)
    rs = setup.r_s[None, :]
    pos = ((rs + u)[..., None] * x_p + (v + chord_dir_y)[..., None] * y_p
           + (w + chord_dir_z)[..., None] * z_p)
    vel, acc_rel = _spectral_derivatives(pos, Om)
    _, theta_dd = _spectral_derivatives(theta, Om)
    cor = np.stack([-vel[..., 1], vel[..., 0], np.zeros_like(vel[..., 0])], axis=-1)
    cen = np.stack([-pos[..., 0], -pos[..., 1], np.zeros_like(pos[..., 0])], axis=-1)
    acc = acc_rel + 2.0 * Om * cor + Om**2 * cen
    m = setup.mass_s[None, :, None]
    force = -m * acc
    m_axis = (-setup.ip_s[None, :] * theta_dd
              - Om**2 * setup.dI_s[None, :] * np.sin(theta) * np.cos(theta))
    moment = np.cross(pos, force) + m_axis[..., None] * x_p
    ws = setup.dr_s
    return np.concatenate(
        [np.einsum("nsk,s->nk", force, ws), np.einsum("nsk,s->nk", moment, ws)], axis=-1
    )


@dataclass(frozen=True)
class HubLoads:
    """Hub loads of the periodic response.

    Attributes
    ----------
    psi : (n,) array
        Azimuth of blade 1, rad.
    fixed : (n, 6) array
        Total hub loads in the hub-fixed frame over the revolution (N, N m).
    mean : (6,) array
        Their mean (H, Y, T and roll, pitch, yaw moments).
    nbrev : dict
        N_b/rev amplitudes, non-dimensional (forces / m0 Omega^2 R^2,
        moments / m0 Omega^2 R^3).
    harmonics : (n_h, 6) array
        Amplitudes of harmonics 0..n_h-1 of the fixed-frame loads, same scaling.
    J_V : float
        Vibration objective, Eq. 1 with K_S = K_M = 1.
    power_W : float
        Eq. 2, J_P = Omega / (2 pi) integral of -M_Hz d psi, W.
    """

    psi: np.ndarray
    fixed: np.ndarray
    mean: np.ndarray
    nbrev: dict
    harmonics: np.ndarray
    J_V: float
    power_W: float


def hub_loads(setup: RotorSetup, rev: Revolution, controls: Controls) -> HubLoads:
    """Hub loads of the N_b identical blades from blade 1's periodic revolution.

    Parameters
    ----------
    setup : RotorSetup
    rev : Revolution
        A periodic revolution (the number of azimuth steps is a multiple of N_b).
    controls : Controls
        The trim controls of the revolution.
    """
    n = rev.psi.size
    nb = setup.n_blades
    f = {k: rev.field(k)[:, 0, :] for k in ("fz", "fy", "mx", "w", "v", "dw", "dv")}
    rot = aero_root_loads(setup, **f) + inertial_root_loads(setup, rev, controls)
    fixed = sum_blades(rot, rev.psi, nb)
    Om, R = setup.omega, setup.radius
    scale = np.array([M0 * Om**2 * R**2] * 3 + [M0 * Om**2 * R**3] * 3)
    spectrum = np.fft.rfft(fixed, axis=0) / n
    amp = 2.0 * np.abs(spectrum)
    amp[0] = np.abs(spectrum[0])
    harmonics = amp / scale
    nbrev = {name: float(harmonics[nb, i]) for i, name in enumerate(LOAD_NAMES)}
    J_V = math.hypot(nbrev["Fx"], nbrev["Fy"], nbrev["Fz"]) + math.hypot(
        nbrev["Mx"], nbrev["My"], nbrev["Mz"]
    )
    mean = fixed.mean(axis=0)
    return HubLoads(
        psi=rev.psi, fixed=fixed, mean=mean, nbrev=nbrev, harmonics=harmonics, J_V=J_V,
        power_W=float(-Om * mean[5]),
    )
