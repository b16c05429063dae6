"""Wake geometry of the free-vortex wake: the blade's vortex system, its relaxation, the inflow.

Frames and units (as :mod:`simulator.inflow`): the non-rotating hub frame,
x aft, y to starboard (the advancing side), z up along the shaft; lengths
per R, velocities per Omega R, time psi = Omega t, circulation per Omega R^2.
Blade 1 is at azimuth psi (from the tail, in the direction of rotation);
the free stream is (mu_x, 0, -lambda_free) (``lambda_free = mu sin alpha_s``,
positive down through the disk); the induced inflow lambda_i = -V_z.

The vortex system of one blade at time psi_j (the wake azimuths
psi_j = j dpsi, wake ages zeta_k = k dpsi, the same step):

* bound vortex: the lifting line (the blade's quarter-chord line, the
  elastic axis here) between the edges of the aerodynamic stations, each
  panel carrying the station's circulation Gamma = L' / (rho V);
* near wake, wake ages 0 to ``zeta_nw``: the trailed vorticity dGamma/dr
  shed from every edge (a trailer of strength Gamma_inboard - Gamma_outboard
  at the circulation of its release time) and the shed vorticity
  dGamma/dpsi (spanwise segments of strength Gamma(psi - zeta) -
  Gamma(psi - zeta + dpsi)), convected rigidly from the blade with the free
  stream and the blade's own induced inflow at release (the sheet is not
  closed at ``zeta_nw``: its inboard part is truncated, the usual
  free-wake treatment, Bhagwat & Leishman, *J. AHS* 46(3), 2001);
* a rolled-up tip vortex from ``zeta_nw`` carrying the peak bound
  circulation of its release time, released at the centroid of the
  outboard trailed vorticity (Betz roll-up; Johnson, *Rotorcraft
  Aeromechanics*, 2013, sec. 8.4), whose markers r(psi, zeta) are free;
* the rest of the trailed vorticity, -max_r Gamma inboard of the peak,
  rolled up into an inboard vortex at the centroid of its negative
  trailers (the root vortex of a uniform loading), convected rigidly as
  the near wake, and the shed vorticity of the rolled-up wake: at every
  age node a spanwise segment from the tip to the inboard vortex carrying
  the change of the tip vortex's strength there, and one closing the
  ladder at its end. The rolled-up wake then conserves circulation
  (Helmholtz): a tip vortex whose strength varies with its release
  azimuth, without the inboard vortex and the shed segments, sheds
  vorticity into nothing at every node, and with the inboard sheet cut
  at ``zeta_nw`` it acts as the wake of a disk loaded with the peak
  circulation everywhere (the trimmed baseline's k_x doubled);
* a far wake continuing the last free turn of every tip vortex by its own
  displacement per turn (the closure of hover; in forward flight it carries
  the vortex further downstream).

Identical blades: blade k's system at time psi_j is blade 1's at time
psi_j + 2 pi k / N_b, so one blade's geometry over a revolution holds the
whole wake.

Relaxation (Bagai & Leishman, *J. AHS* 40(3), 1995): the markers obey
d r / d psi + d r / d zeta = V(r), V the free stream plus the velocity
induced by every vortex of the rotor. The periodic solution is iterated by
integrating along the characteristics psi - zeta = const with the
trapezoidal (predictor-corrector) rule, the velocities from the previous
iterate (pseudo-implicit), and relaxing:
r <- r + omega (r_new - r). The trapezoidal characteristic step is the
second-order, two-point counterpart of Bagai & Leishman's five-point
central differences (stated as a simplification of their scheme).
"""

import math
from dataclasses import dataclass

import numpy as np

from simulator.inflow.free_wake.biot_savart import LAMB_ALPHA, wake_velocity


@dataclass(frozen=True)
class WakeGrid:
    """The discretization and the fixed physical constants of a free wake (non-dimensional).

    Attributes
    ----------
    n_blades : int
    n_psi : int
        Wake azimuths (and age steps) per revolution; a multiple of n_blades.
    n_near : int
        Age steps of the near wake (0: the tip vortex leaves the blade).
    n_tip : int
        Free age steps of every tip vortex (n_tip + 1 markers).
    n_far : int
        Age steps of the far wake (continuation of the last free turn;
        0 unless ``n_tip >= n_psi``).
    r : (n_a,) array
        The blade's aerodynamic stations, r/R.
    edges : (n_a + 1,) array
        The edges of their panels, r/R (root cut-out, mid-points, tip).
    core0 : float
        Initial core radius r_c0 / R of the tip vortex.
    sheet_core : float
        Core radius / R of the bound vortex and the near-wake trailers and
        shed segments (a diffuse sheet, not a rolled-up vortex).
    viscosity : float
        nu / (Omega R^2).
    a_1 : float
        Turbulent-viscosity coefficient of the core growth.
    """

    n_blades: int
    n_psi: int
    n_near: int
    n_tip: int
    n_far: int
    r: np.ndarray
    edges: np.ndarray
    core0: float
    sheet_core: float
    viscosity: float
    a_1: float

    @property
    def step(self) -> float:
        """Azimuth and age step dpsi, rad."""
        return 2.0 * math.pi / self.n_psi

    @property
    def offsets(self) -> np.ndarray:
        """Time-index offset of every blade's system (identical blades)."""
        return (np.arange(self.n_blades) * (self.n_psi // self.n_blades)).astype(np.int64)

    def core(self, age, gamma) -> np.ndarray:
        """Core radius / R at wake age ``age`` (rad) of a vortex of circulation ``gamma``."""
        delta = 1.0 + self.a_1 * np.abs(gamma) / self.viscosity
        return np.sqrt(self.core0**2 + 4.0 * LAMB_ALPHA * delta * self.viscosity * age)


@dataclass(frozen=True)
class Loading:
    """What the rotor gives the wake: blade 1's circulation and position at the wake azimuths.

    Attributes
    ----------
    gamma : (n_psi, n_a) array
        Bound circulation Gamma / (Omega R^2) at psi_j and the stations.
    z : (n_psi, n_a) array
        Height of the stations above the hub plane / R (precone and flap).
    mu_x : float
        Free stream along x (aft), per Omega R.
    lambda_free : float
        Free stream down through the disk, per Omega R.
    """

    gamma: np.ndarray
    z: np.ndarray
    mu_x: float
    lambda_free: float

    @property
    def free_stream(self) -> np.ndarray:
        return np.array([self.mu_x, 0.0, -self.lambda_free])


def _at_edges(grid: WakeGrid, field: np.ndarray) -> np.ndarray:
    """A station field (n_psi, n_a) at the panel edges (n_psi, n_a + 1), linearly."""
    return np.array([np.interp(grid.edges, grid.r, row) for row in field])


def tip_vortex_strength(grid: WakeGrid, gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Peak bound circulation and roll-up radius of every release azimuth, (n_psi,) each.

    The tip vortex carries max_r Gamma (>= 0); it rolls up at the centroid of
    the trailed vorticity outboard of the peak, sum r_m g_m / sum g_m over the
    positive trailer strengths g_m = Gamma_(m-1) - Gamma_m (the tip when
    there is none).
    """
    strength, radius, _ = rolled_up_vortices(grid, gamma)
    return strength, radius


def rolled_up_vortices(grid: WakeGrid, gamma: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Peak circulation, tip and inboard roll-up radii of every release azimuth, (n_psi,) each.

    The trailed vorticity inboard of the peak totals -max_r Gamma; it rolls
    up into the inboard vortex at the centroid of its negative trailers
    (the root edge when there is none), as the outboard part does into the
    tip vortex (:func:`tip_vortex_strength`).
    """
    peak = np.argmax(gamma, axis=1)[:, None]
    strength = np.maximum(gamma.max(axis=1), 0.0)
    trail = _trailer_strengths(gamma)
    edge = np.arange(trail.shape[1])[None, :]
    outer = np.where(edge > peak, np.maximum(trail, 0.0), 0.0)
    inner = np.where(edge <= peak, np.maximum(-trail, 0.0), 0.0)
    total, total_in = outer.sum(axis=1), inner.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        radius = np.where(total > 0.0, outer @ grid.edges / total, 1.0)
        inboard = np.where(total_in > 0.0, inner @ grid.edges / total_in, float(grid.edges[0]))
    return strength, radius, inboard


def _trailer_strengths(gamma: np.ndarray) -> np.ndarray:
    """Trailed circulation at every edge, (n_psi, n_a + 1): Gamma_(m-1) - Gamma_m."""
    padded = np.pad(gamma, ((0, 0), (1, 1)))
    return padded[:, :-1] - padded[:, 1:]


def released(grid: WakeGrid, load: Loading, table: np.ndarray, r, index, age) -> np.ndarray:
    """Position of the wake point shed at r/R ``r`` by blade 1 at time index ``index``, age ``age``.

    Convected rigidly from the blade with the free stream and the blade's
    induced inflow at release (``table``, (n_psi, n_a)): the near wake.
    ``r``, ``index`` and ``age`` broadcast together; returns (..., 3).
    """
    r, index, age = np.broadcast_arrays(np.asarray(r, float), np.asarray(index), np.asarray(age,
                                                                                          float))
    index = index % grid.n_psi
    psi = index * grid.step
    # np.interp along each row (constant beyond the end stations)
    i = np.clip(np.searchsorted(grid.r, r) - 1, 0, grid.r.size - 2)
    w = np.clip((r - grid.r[i]) / (grid.r[i + 1] - grid.r[i]), 0.0, 1.0)
    z0 = (1.0 - w) * load.z[index, i] + w * load.z[index, i + 1]
    lam = (1.0 - w) * table[index, i] + w * table[index, i + 1]
    x = r * np.cos(psi) + load.mu_x * age
    y = r * np.sin(psi)
    z = z0 - (load.lambda_free + lam) * age
    return np.stack([x, y, z], axis=-1)


def rigid_tip_vortex(grid: WakeGrid, load: Loading, table: np.ndarray, lambda_0: float
                     ) -> np.ndarray:
    """Starting tip markers (n_psi, n_tip + 1, 3): a rigid wake in the uniform ``lambda_0``."""
    _, radius = tip_vortex_strength(grid, load.gamma)
    j = np.arange(grid.n_psi)[:, None]
    k = np.arange(grid.n_tip + 1)[None, :]
    lag = grid.n_near + k
    index = (j - lag) % grid.n_psi
    age = lag * grid.step
    uniform = np.full_like(table, lambda_0)
    return released(grid, load, uniform, radius[index], index, age)


def _far_wake(grid: WakeGrid, tip: np.ndarray) -> np.ndarray:
    """The tip markers continued by the far wake, (n_psi, n_tip + 1 + n_far, 3)."""
    if grid.n_far == 0:
        return tip
    n = grid.n_psi
    shift = tip[:, -1] - tip[:, -1 - n]
    extra = []
    for f in range(1, grid.n_far + 1):
        turns = (f - 1) // n + 1
        extra.append(tip[:, grid.n_tip + f - turns * n] + turns * shift)
    return np.concatenate([tip, np.stack(extra, axis=1)], axis=1)


def vortex_system(grid: WakeGrid, load: Loading, table: np.ndarray, tip: np.ndarray):
    """Blade 1's vortex segments at every wake time: a, b (n_psi, n_s, 3), gamma, rc (n_psi, n_s).

    The bound panels, the near-wake trailers and shed segments and the tip
    vortex with its far wake (module docstring).
    """
    n, nn, h = grid.n_psi, grid.n_near, grid.step
    j = np.arange(n)
    gamma = load.gamma
    strength, _, inboard = rolled_up_vortices(grid, gamma)
    a_parts, b_parts, g_parts, c_parts = [], [], [], []
    # near wake: points of every edge at ages 0 .. n_near, (n_psi, n_near + 1, n_e, 3)
    k = np.arange(nn + 1)
    index = (j[:, None, None] - k[None, :, None]) % n
    near = released(grid, load, table, grid.edges[None, None, :], index,
                    (k * h)[None, :, None])
    # bound panels
    a_parts.append(near[:, 0, :-1])
    b_parts.append(near[:, 0, 1:])
    g_parts.append(gamma)
    c_parts.append(np.full(gamma.shape, grid.sheet_core))
    trail = _trailer_strengths(gamma)
    for kk in range(nn):
        t0, t1 = (j - kk) % n, (j - kk - 1) % n
        g = 0.5 * (trail[t0] + trail[t1])
        a_parts.append(near[:, kk])
        b_parts.append(near[:, kk + 1])
        g_parts.append(g)
        c_parts.append(np.full(g.shape, grid.sheet_core))
        if kk >= 1:
            g_shed = gamma[t0] - gamma[(j - kk + 1) % n]
            a_parts.append(near[:, kk, :-1])
            b_parts.append(near[:, kk, 1:])
            g_parts.append(g_shed)
            c_parts.append(np.full(g_shed.shape, grid.sheet_core))
    # tip vortex and far wake
    full = _far_wake(grid, tip)
    m = full.shape[1] - 1
    seg = np.arange(m)
    rel0 = (j[:, None] - nn - seg[None, :]) % n
    rel1 = (rel0 - 1) % n
    g_tip = 0.5 * (strength[rel0] + strength[rel1])
    # inboard vortex (rigid from its release, as the near wake) and the shed vorticity of the
    # rolled-up wake: node k of the ladder sheds g_(k-1) - g_k from the tip to the inboard vortex
    lag = nn + np.arange(m + 1)
    index = (j[:, None] - lag[None, :]) % n
    inner = released(grid, load, table, inboard[index], index, lag[None, :] * h)
    a_parts.append(inner[:, :-1])
    b_parts.append(inner[:, 1:])
    g_parts.append(-g_tip)
    c_parts.append(np.full(g_tip.shape, grid.sheet_core))
    padded = np.pad(g_tip, ((0, 0), (1, 1)))
    shed = (padded[:, :-1] - padded[:, 1:])[:, 1:]
    a_parts.append(full[:, 1:])
    b_parts.append(inner[:, 1:])
    g_parts.append(shed)
    c_parts.append(np.full(shed.shape, grid.sheet_core))
    a_parts.append(full[:, :-1])
    b_parts.append(full[:, 1:])
    g_parts.append(g_tip)
    c_parts.append(grid.core((nn + seg[None, :] + 0.5) * h, g_tip))
    a = np.ascontiguousarray(np.concatenate(a_parts, axis=1))
    b = np.ascontiguousarray(np.concatenate(b_parts, axis=1))
    g = np.ascontiguousarray(np.concatenate(g_parts, axis=1))
    rc = np.ascontiguousarray(np.concatenate(c_parts, axis=1))
    return a, b, g, rc


def induced_at(grid: WakeGrid, system, points: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Velocity induced by the whole rotor wake at ``points`` (n_p, 3) of time indices ``times``."""
    a, b, g, rc = system
    out = np.zeros((points.shape[0], 3))
    wake_velocity(np.ascontiguousarray(points, dtype=float),
                  np.ascontiguousarray(times, dtype=np.int64), a, b, g, rc, grid.offsets, out)
    return out


def relax(grid: WakeGrid, load: Loading, table: np.ndarray, tip: np.ndarray,
          relaxation: float) -> tuple[np.ndarray, float]:
    """One relaxation sweep of the tip-vortex markers; the new markers and their change (/R).

    The change is the RMS of r_new - r over the markers of the first turn of
    wake age (the part that passes the disk; the older markers, several R
    downstream in forward flight, take longest to settle and matter least).

    The release markers (age ``zeta_nw``) follow the near wake; every other
    marker is integrated from the one of the previous azimuth and age with
    the trapezoidal rule, d r = dpsi (V(r_(j,k)) + V(r_(j-1,k-1))) / 2, the
    velocities of the current geometry.
    """
    n, h = grid.n_psi, grid.step
    system = vortex_system(grid, load, table, tip)
    times = np.repeat(np.arange(n), grid.n_tip + 1)
    vel = induced_at(grid, system, tip.reshape(-1, 3), times).reshape(tip.shape)
    vel += load.free_stream
    _, radius = tip_vortex_strength(grid, load.gamma)
    j = np.arange(n)
    new = np.empty_like(tip)
    start = (j - grid.n_near) % n
    new[:, 0] = released(grid, load, table, radius[start], start, grid.n_near * h)
    before = (j - 1) % n
    for k in range(1, grid.n_tip + 1):
        new[:, k] = new[before, k - 1] + 0.5 * h * (vel[:, k] + vel[before, k - 1])
    first = max(1, min(grid.n_tip + 1, grid.n_psi - grid.n_near + 1))
    change = float(np.sqrt(np.mean(np.sum((new - tip)[:, :first] ** 2, axis=-1))))
    return tip + relaxation * (new - tip), change


def blade_inflow(grid: WakeGrid, load: Loading, table: np.ndarray, tip: np.ndarray
                 ) -> np.ndarray:
    """Induced inflow lambda_i = -V_z at blade 1's stations at the wake azimuths, (n_psi, n_a).

    Every blade's bound, near-wake and tip vortices count (blade 1's own
    bound vortex induces nothing on its own line: the lifting line).
    """
    n = grid.n_psi
    system = vortex_system(grid, load, table, tip)
    psi = np.arange(n) * grid.step
    pts = np.stack([grid.r[None, :] * np.cos(psi)[:, None],
                    grid.r[None, :] * np.sin(psi)[:, None], load.z], axis=-1)
    times = np.repeat(np.arange(n), grid.r.size)
    vel = induced_at(grid, system, pts.reshape(-1, 3), times)
    return -vel[:, 2].reshape(n, grid.r.size)
