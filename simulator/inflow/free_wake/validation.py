"""Validation cases of the free wake: prescribed uniform loading in hover and forward flight.

A rotor of constant bound circulation along the span (uniform disk loading
in hover: dT = rho Omega r Gamma dr with Gamma constant), no blade motion,
the wake relaxed with the circulation fixed: the wake alone, against

* momentum theory in hover: the induced-power factor
  kappa = C_Pi / (C_T^1.5 / sqrt 2), 1.05-1.25 for real rotors (Leishman,
  *Principles of Helicopter Aerodynamics*, 2nd ed. 2006, sec. 2.6);
* Landgrebe's generalized hover tip-vortex geometry (United Aircraft
  Research Laboratories report, 1971; Leishman 2006, sec. 10.6):
  :func:`landgrebe_tip_vortex`;
* Glauert's momentum inflow in forward flight and the fore-aft gradient
  k_x of lambda_i = lambda_0 (1 + k_x r cos psi + k_y r sin psi) between
  the vortex-cylinder value tan(chi/2) (Coleman, Feingold & Stempin 1945)
  and Pitt & Peters' (15 pi / 32) tan(chi/2) (Pitt & Peters 1981).
"""

import dataclasses
import math

import numpy as np

from simulator.inflow import make_inflow
from simulator.inflow.disk import momentum_inflow
from simulator.inflow.free_wake.biot_savart import wake_velocity
from simulator.inflow.free_wake.geometry import (
    Loading,
    WakeGrid,
    blade_inflow,
    relax,
    rigid_tip_vortex,
    vortex_system,
)


def gauss_stations(n: int = 12, cut: float = 0.2) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre stations over [cut, 1] (as the response's) and their panel edges, r/R."""
    x, w = np.polynomial.legendre.leggauss(n)
    r = cut + 0.5 * (1.0 - cut) * (x + 1.0)
    edges = np.concatenate([[cut], cut + np.cumsum(0.5 * (1.0 - cut) * w)])
    edges[-1] = 1.0
    return r, edges


def uniform_wake(grid: WakeGrid, CT: float, mu_x: float, lambda_free: float, sweeps: int,
                 relaxation: float = 0.5) -> dict:
    """Relax the wake of a constant circulation giving ``CT``; the wake and its inflow.

    Returns
    -------
    dict
        ``gamma`` (the circulation / (Omega R^2)), ``tip`` (markers / R),
        ``ages`` (rad), ``change`` (last RMS marker change / R), ``inflow``
        (n_psi, n_a) lambda_i at the stations, ``CT`` and ``CP_induced``
        (from the circulation and the inflow), ``kappa``.
    """
    cut = grid.edges[0]
    gamma = CT * math.pi / (grid.n_blades * 0.5 * (1.0 - cut**2))
    shape = (grid.n_psi, grid.r.size)
    load = Loading(np.full(shape, gamma), np.zeros(shape), mu_x, lambda_free)
    lam0 = momentum_inflow(CT, mu_x, lambda_free)[0]
    table = np.full(shape, lam0)
    tip = rigid_tip_vortex(grid, load, table, lam0)
    change = math.inf
    for _ in range(sweeps):
        tip, change = relax(grid, load, table, tip, relaxation)
    lam = blade_inflow(grid, load, table, tip)
    dr = np.diff(grid.edges)
    ct = grid.n_blades / math.pi * float(np.sum(gamma * grid.r * dr))
    cp = grid.n_blades / math.pi * float(np.sum(gamma * grid.r * lam.mean(axis=0) * dr))
    return {"gamma": gamma, "tip": tip, "change": change, "inflow": lam, "CT": ct,
            "CP_induced": cp, "kappa": cp / (ct**1.5 / math.sqrt(2.0)),
            "ages": (grid.n_near + np.arange(grid.n_tip + 1)) * grid.step}


def first_harmonic(grid: WakeGrid, inflow: np.ndarray, r_min: float = 0.0) -> dict:
    """Area mean (weights r dr) and the gradients k_x, k_y of an inflow (n_psi, n_a).

    k_x, k_y: the least-squares r cos psi and r sin psi coefficients over the
    disk (weights r dr), divided by the area mean (as for Peters-He in
    docs/inflow.md).
    """
    psi = np.arange(grid.n_psi) * grid.step
    keep = grid.r >= r_min
    r, w = grid.r[keep], (grid.r * np.diff(grid.edges))[keep]
    lam = inflow[:, keep]
    rr, pp = np.meshgrid(r, psi)
    sw = np.sqrt(np.broadcast_to(w, lam.shape).ravel())
    basis = np.stack([np.ones(rr.size), (rr * np.cos(pp)).ravel(), (rr * np.sin(pp)).ravel()], 1)
    _, cx, cy = np.linalg.lstsq(basis * sw[:, None], lam.ravel() * sw, rcond=None)[0]
    mean = float(np.sum(lam * w[None, :]) / (lam.shape[0] * w.sum()))
    return {"mean": mean, "k_x": float(cx / mean), "k_y": float(cy / mean)}


def disk_inflow(grid: WakeGrid, load: Loading, table: np.ndarray, tip: np.ndarray,
                n_r: int = 25, n_psi: int = 72, system=None) -> dict:
    """The wake's time-averaged induced inflow over the disk, at points fixed in the hub frame.

    Momentum theory (Glauert) and the vortex cylinder (Coleman, Feingold &
    Stempin, NACA ARR L5E10, 1945; Castles & De Leeuw, NACA Report 1184,
    1954) give the inflow of an actuator disk: the induced velocity of the
    wake at fixed points of the disk, averaged over the blade passages (an
    infinite number of blades). A blade's own stations see more: its own
    bound vortex's trailers start on it (the lifting line's tip and root
    loss), a share that falls as 1/N_b at a given thrust and, for a
    circulation that ends abruptly, depends on the core of the trailers.
    This is the comparable quantity: the velocity of every blade's vortex
    system at the points (r_i, psi_m) of the cone of the blade's mean
    height, r_i uniform over the blade's span (the root cut-out to the
    tip, cell centres), averaged over the wake time steps of one blade
    passage (the wake is periodic with it). ``system``: the segments to
    use (a, b, gamma, rc of
    :func:`~simulator.inflow.free_wake.geometry.vortex_system`) if not
    those of ``tip``.

    Returns
    -------
    dict
        ``r``, ``psi`` (rad), ``inflow`` (n_psi, n_r) and the area mean and
        gradients of :func:`first_harmonic`'s form (weights r dr):
        ``mean``, ``k_x``, ``k_y``.
    """
    cut = float(grid.edges[0])
    r = cut + (np.arange(n_r) + 0.5) * (1.0 - cut) / n_r
    psi = np.arange(n_psi) * 2.0 * math.pi / n_psi
    z = np.interp(r, grid.r, load.z.mean(axis=0))
    pts = np.stack([r[None, :] * np.cos(psi)[:, None], r[None, :] * np.sin(psi)[:, None],
                    np.broadcast_to(z, (n_psi, n_r))], axis=-1).reshape(-1, 3)
    a, b, g, rc = vortex_system(grid, load, table, tip) if system is None else system
    passage = grid.n_psi // grid.n_blades
    lam = np.zeros(pts.shape[0])
    out = np.zeros((pts.shape[0], 3))
    for t in range(passage):
        wake_velocity(pts, np.full(pts.shape[0], t, dtype=np.int64), a, b, g, rc, grid.offsets,
                      out)
        lam -= out[:, 2]
    lam = (lam / passage).reshape(n_psi, n_r)
    rr, pp = np.meshgrid(r, psi)
    sw = np.sqrt(rr).ravel()
    basis = np.stack([np.ones(rr.size), (rr * np.cos(pp)).ravel(), (rr * np.sin(pp)).ravel()], 1)
    _, cx, cy = np.linalg.lstsq(basis * sw[:, None], lam.ravel() * sw, rcond=None)[0]
    mean = float(np.sum(lam * r[None, :]) / (n_psi * r.sum()))
    return {"r": r, "psi": psi, "inflow": lam, "mean": mean, "k_x": float(cx / mean),
            "k_y": float(cy / mean)}


def lattice_disk_inflow(grid: WakeGrid, load: Loading, table: np.ndarray, turns: float = 2.0
                        ) -> dict:
    """:func:`disk_inflow` of the rigid vortex lattice of the same loading: no roll-up.

    Every trailer (dGamma/dr at every panel edge) and every shed segment
    (dGamma/dpsi) kept over ``turns`` of wake age, convected rigidly as the
    near wake (free stream and the blade's inflow at release): the
    prescribed, undistorted wake of the distributed vorticity (the vortex
    counterpart of the actuator disk's linear theory), against which the
    rolled-up free wake's tip and inboard vortices can be judged.
    """
    lattice = dataclasses.replace(grid, n_near=round(turns * grid.n_psi), n_tip=1, n_far=0)
    tip = rigid_tip_vortex(lattice, load, table, float(table.mean()))
    a, b, g, rc = vortex_system(lattice, load, table, tip)
    g = g.copy()
    g[:, -3:] = 0.0  # the rolled-up tip and inboard vortices and their shed segment
    return disk_inflow(lattice, load, table, tip, system=(a, b, g, rc))


def peters_he_inflow(lift: np.ndarray, r: np.ndarray, dr: np.ndarray, mu_x: float,
                     lambda_free: float, CT: float, n_out: int, harmonics: int = 4,
                     max_degree: int = 5, revolutions: int = 12) -> np.ndarray:
    """Peters-He's periodic inflow under a given periodic blade loading (the wake's loading).

    The finite-state wake of Peters & He (*J. Aircraft* 32(2), 1995) marched
    with RK4 at the loading's steps (the half steps take the mean of the
    neighbouring steps) for ``revolutions`` revolutions from its steady
    uniform-loading start, then blade 1's lambda_i recorded over one more.

    Parameters
    ----------
    lift : (n_steps, n_b, n_a) array
        dL/dr / (rho (Omega R)^2 R) of every blade at every step (blade b at
        psi + 2 pi b / n_b).
    r, dr : (n_a,) arrays
        Stations r/R and their quadrature weights.
    mu_x, lambda_free : float
        Free stream in the hub frame, per Omega R.
    CT : float
        Thrust coefficient (the start).
    n_out : int
        Azimuths of the returned table (a divisor of n_steps).
    harmonics, max_degree : int
        M and P of the model.
    revolutions : int

    Returns
    -------
    (n_out, n_a) array
        lambda_i of blade 1.
    """
    n, n_b = lift.shape[0], lift.shape[1]
    model = make_inflow("peters-he", n_b, harmonics=harmonics, max_degree=max_degree)
    x = model.initial_states(CT, mu_x, momentum_inflow(CT, mu_x, lambda_free)[1])
    h = 2.0 * math.pi / n
    spread = 2.0 * math.pi * np.arange(n_b) / n_b

    def rate(x, j, half):
        load = 0.5 * (lift[j % n] + lift[(j + 1) % n]) if half else lift[j % n]
        psi = (j + 0.5 * half) * h + spread
        return model.rates(x, load, r, psi, mu_x, lambda_free + model.mean_inflow(x), dr)

    out = np.zeros((n_out, r.size))
    stride = n // n_out
    for j in range(n * (revolutions + 1)):
        if j >= n * revolutions and j % stride == 0:
            out[(j % n) // stride] = model.velocity(x, r, np.full(r.size, (j % n) * h))
        k1 = rate(x, j, 0)
        k2 = rate(x + 0.5 * h * k1, j, 1)
        k3 = rate(x + 0.5 * h * k2, j, 1)
        k4 = rate(x + h * k3, j + 1, 0)
        x = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return out


def landgrebe_tip_vortex(ages, CT: float, solidity: float, twist_deg: float, n_blades: int
                         ) -> tuple[np.ndarray, np.ndarray]:
    """Landgrebe's generalized tip-vortex geometry in hover: r/R and z/R at the wake ages.

    r/R = 0.78 + 0.22 exp(-(0.145 + 27 C_T) zeta); z/R = k_1 zeta up to
    zeta = 2 pi / N_b, then with the slope k_2, k_1 = -0.25 (C_T / sigma +
    0.001 theta_tw), k_2 = -(1.41 + 0.0141 theta_tw) (C_T / 2)^(1/2),
    theta_tw the linear twist in deg (negative for washout).
    """
    ages = np.asarray(ages, dtype=float)
    radius = 0.78 + 0.22 * np.exp(-(0.145 + 27.0 * CT) * ages)
    k1 = -0.25 * (CT / solidity + 0.001 * twist_deg)
    k2 = -(1.41 + 0.0141 * twist_deg) * math.sqrt(CT / 2.0)
    passage = 2.0 * math.pi / n_blades
    z = np.where(ages <= passage, k1 * ages, k1 * passage + k2 * (ages - passage))
    return radius, z
