"""Biot-Savart law of straight vortex segments with a Vatistas (n = 2) viscous core.

A straight segment from A to B of circulation Gamma induces at a point P
(Katz & Plotkin, *Low-Speed Aerodynamics*, 2nd ed. 2001, sec. 10.4.5)

    V = Gamma / (4 pi) (r_1 x r_2) / |r_1 x r_2|^2  r_0 . (r_1 / |r_1| - r_2 / |r_2|),

r_1 = P - A, r_2 = P - B, r_0 = B - A; the singular inviscid profile is
desingularised with the Vatistas core of index n = 2 (Vatistas, Kozel &
Mih, *Experiments in Fluids* 11, 1991; Bhagwat & Leishman, *J. AHS* 47(1),
2002), which multiplies it by h^2 / (r_c^4 + h^4)^(1/2) (h the distance of
P from the segment's line, r_c the core radius):

    V = Gamma / (4 pi) (r_1 x r_2) r_0 . (r_1 / |r_1| - r_2 / |r_2|)
        / (|r_0|^2 (r_c^4 + h^4)^(1/2)).

An infinite line gives the Vatistas profile V = Gamma h / (2 pi (r_c^4 + h^4)^(1/2)),
Gamma / (2 pi h) far from the core and 0 on the axis.

Core growth with wake age zeta (Squire 1965, with the turbulent viscosity
ratio delta of Bhagwat & Leishman 2000):
r_c(zeta) = (r_c0^2 + 4 alpha delta nu zeta / Omega)^(1/2), alpha = 1.25643,
delta = 1 + a_1 Gamma / nu.
"""

import math

import numpy as np
from numba import njit

#: Lamb's constant of the core growth (Squire 1965)
LAMB_ALPHA = 1.25643


@njit(cache=True)
def segment_velocity(px, py, pz, ax, ay, az, bx, by, bz, gamma, rc):
    """Velocity (3 floats) induced at P by the segment A -> B of circulation ``gamma``, core ``rc``.

    Zero on the segment's line and at its ends.
    """
    return _segment(px, py, pz, ax, ay, az, bx, by, bz, gamma, rc * rc * rc * rc)


@njit(cache=True, fastmath=True, inline="always")
def _segment(px, py, pz, ax, ay, az, bx, by, bz, gamma, rc4):
    """:func:`segment_velocity` with the core radius to the fourth power ``rc4``."""
    r1x, r1y, r1z = px - ax, py - ay, pz - az
    r2x, r2y, r2z = px - bx, py - by, pz - bz
    r0x, r0y, r0z = bx - ax, by - ay, bz - az
    cx = r1y * r2z - r1z * r2y
    cy = r1z * r2x - r1x * r2z
    cz = r1x * r2y - r1y * r2x
    l0 = r0x * r0x + r0y * r0y + r0z * r0z
    n1 = math.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
    n2 = math.sqrt(r2x * r2x + r2y * r2y + r2z * r2z)
    if l0 < 1e-24 or n1 < 1e-12 or n2 < 1e-12:
        return 0.0, 0.0, 0.0
    c2 = cx * cx + cy * cy + cz * cz
    h2 = c2 / l0
    dot = (r0x * r1x + r0y * r1y + r0z * r1z) / n1 - (r0x * r2x + r0y * r2y + r0z * r2z) / n2
    f = gamma / (4.0 * math.pi) * dot / (l0 * math.sqrt(rc4 + h2 * h2))
    return f * cx, f * cy, f * cz


@njit(cache=True)
def induced_velocity(points, a, b, gamma, rc, out):
    """Velocity at ``points`` (n_p, 3) of the segments ``a`` -> ``b`` (n_s, 3), added to ``out``."""
    for p in range(points.shape[0]):
        px, py, pz = points[p, 0], points[p, 1], points[p, 2]
        sx = sy = sz = 0.0
        for s in range(a.shape[0]):
            if gamma[s] == 0.0:
                continue
            vx, vy, vz = segment_velocity(px, py, pz, a[s, 0], a[s, 1], a[s, 2],
                                          b[s, 0], b[s, 1], b[s, 2], gamma[s], rc[s])
            sx += vx
            sy += vy
            sz += vz
        out[p, 0] += sx
        out[p, 1] += sy
        out[p, 2] += sz


@njit(cache=True)
def wake_velocity(points, point_time, a, b, gamma, rc, offsets, out):
    """Velocity at points of several times from the wake systems of all blades, into ``out``.

    The sum of :func:`segment_velocity` over the segments of every blade's
    system at each point's time, in single precision (relative error of
    order 1e-6 against the double-precision :func:`induced_velocity`, far
    below the wake's tolerances; the points of one time share the segments,
    so the inner loop over them vectorizes).

    Parameters
    ----------
    points : (n_p, 3) array
        Where the velocity is wanted.
    point_time : (n_p,) int array
        The wake time index j of each point (blade 1 at psi_j).
    a, b : (n_t, n_s, 3) arrays
        Segment ends of blade 1's wake system at every time index.
    gamma, rc : (n_t, n_s) arrays
        Their circulation and core radius.
    offsets : (n_b,) int array
        Time-index offset of every blade: blade k's system at time j is blade
        1's at time j + offsets[k] (identical blades).
    out : (n_p, 3) array
        Overwritten with the induced velocity.
    """
    n_t = a.shape[0]
    order = np.argsort(point_time, kind="mergesort")
    start = np.zeros(n_t + 1, dtype=np.int64)
    for p in range(point_time.size):
        start[point_time[p] % n_t + 1] += 1
    start = np.cumsum(start)
    pts = points[order]
    f32 = np.float32
    vx = np.zeros(order.size, f32)
    vy = np.zeros(order.size, f32)
    vz = np.zeros(order.size, f32)
    _grouped(pts[:, 0].astype(f32), pts[:, 1].astype(f32), pts[:, 2].astype(f32), start,
             a[:, :, 0].astype(f32), a[:, :, 1].astype(f32), a[:, :, 2].astype(f32),
             b[:, :, 0].astype(f32), b[:, :, 1].astype(f32), b[:, :, 2].astype(f32),
             gamma.astype(f32), (rc * rc * rc * rc).astype(f32), offsets, vx, vy, vz)
    for i in range(order.size):
        out[order[i], 0] = vx[i]
        out[order[i], 1] = vy[i]
        out[order[i], 2] = vz[i]


@njit(cache=True, fastmath=True)
def _grouped(px, py, pz, start, ax, ay, az, bx, by, bz, gamma, rc4, offsets, vx, vy, vz):
    """:func:`wake_velocity`'s sum, the points sorted by time (``start``: the first of each)."""
    n_t, n_s = ax.shape
    tiny = np.float32(1e-30)
    quarter = np.float32(0.25 / math.pi)
    for j in range(n_t):
        p0, p1 = start[j], start[j + 1]
        if p1 == p0:
            continue
        for k in range(offsets.size):
            t = (j + offsets[k]) % n_t
            for s in range(n_s):
                g = gamma[t, s]
                if g == 0.0:
                    continue
                sax, say, saz = ax[t, s], ay[t, s], az[t, s]
                sbx, sby, sbz = bx[t, s], by[t, s], bz[t, s]
                r0x, r0y, r0z = sbx - sax, sby - say, sbz - saz
                l0 = r0x * r0x + r0y * r0y + r0z * r0z + tiny
                c4 = rc4[t, s]
                q = quarter * g / l0
                for p in range(p0, p1):
                    r1x, r1y, r1z = px[p] - sax, py[p] - say, pz[p] - saz
                    r2x, r2y, r2z = px[p] - sbx, py[p] - sby, pz[p] - sbz
                    cx = r1y * r2z - r1z * r2y
                    cy = r1z * r2x - r1x * r2z
                    cz = r1x * r2y - r1y * r2x
                    n1 = math.sqrt(r1x * r1x + r1y * r1y + r1z * r1z + tiny)
                    n2 = math.sqrt(r2x * r2x + r2y * r2y + r2z * r2z + tiny)
                    h2 = (cx * cx + cy * cy + cz * cz) / l0
                    dot = ((r0x * r1x + r0y * r1y + r0z * r1z) / n1
                           - (r0x * r2x + r0y * r2y + r0z * r2z) / n2)
                    f = q * dot / math.sqrt(c4 + h2 * h2)
                    vx[p] += f * cx
                    vy[p] += f * cy
                    vz[p] += f * cz


def core_radius(r_c0: float, age, gamma: float, nu: float, omega: float, a_1: float) -> np.ndarray:
    """Core radius r_c(zeta) = (r_c0^2 + 4 alpha delta nu zeta / Omega)^(1/2), m.

    Parameters
    ----------
    r_c0 : float
        Initial core radius, m.
    age : array_like
        Wake age zeta, rad.
    gamma : float
        Vortex circulation, m^2/s (its magnitude sets delta = 1 + a_1 Gamma / nu).
    nu : float
        Kinematic viscosity, m^2/s.
    omega : float
        Rotor speed, rad/s.
    a_1 : float
        Turbulent-viscosity coefficient (Bhagwat & Leishman 2000: of order 1e-4).
    """
    delta = 1.0 + a_1 * abs(gamma) / nu
    return np.sqrt(r_c0**2 + 4.0 * LAMB_ALPHA * delta * nu * np.asarray(age, dtype=float) / omega)
