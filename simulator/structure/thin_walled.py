"""Thin-walled closed cell: area properties, Bredt-Batho torsion, shear centre.

A cell is a closed polygon of straight walls, each of constant thickness,
in section coordinates (x chordwise aft from the leading edge, z up), m.
Wall thickness is small against the cell size (thin-wall theory: properties
are line integrals of t ds along the wall mid-lines).

References
----------
Megson, T. H. G., *Aircraft Structures for Engineering Students*, 4th ed.,
Butterworth-Heinemann, 2007: ch. 16 (shear of closed sections, shear centre),
ch. 18 (torsion of closed sections, Bredt-Batho).
"""

from dataclasses import dataclass

import numpy as np
from numba import njit


@dataclass(frozen=True)
class CellProperties:
    """Area properties of one thin-walled closed cell.

    Attributes
    ----------
    area : float
        Wall material area, m^2.
    x_c, z_c : float
        Centroid of the wall material, m.
    I_xx : float
        Second moment about the horizontal centroidal axis (flap bending), m^4.
    I_zz : float
        Second moment about the vertical centroidal axis (lag bending), m^4.
    I_xz : float
        Product of inertia about the centroid, m^4.
    enclosed_area : float
        Area enclosed by the wall mid-line, m^2.
    ds_over_t : float
        Integral of ds / t around the cell, dimensionless.
    torsion_constant : float
        Bredt-Batho J = 4 A^2 / (integral ds / t), m^4.
    x_sc : float
        Chordwise position of the shear centre (vertical shear through it
        produces no twist), m.
    min_thickness : float
        Thinnest wall, m (where the torsional shear stress q / t peaks).
    """

    area: float
    x_c: float
    z_c: float
    I_xx: float
    I_zz: float
    I_xz: float
    enclosed_area: float
    ds_over_t: float
    torsion_constant: float
    x_sc: float
    min_thickness: float


def cell_properties(points: np.ndarray, thickness: np.ndarray, n_sub: int = 40) -> CellProperties:
    """Properties of the closed cell through ``points`` (walls i -> i+1, last -> first).

    Parameters
    ----------
    points : array (n, 2)
        Wall mid-line vertices (x, z), m, in order around the cell.
    thickness : array (n,)
        Thickness of wall i (from vertex i to i+1), m.
    n_sub : int
        Sub-divisions per wall for the shear-flow integration.
    """
    p = np.asarray(points, dtype=float)
    t = np.asarray(thickness, dtype=float)
    q = np.roll(p, -1, axis=0)
    # sub-divide the walls into short straight pieces (mid-points, lengths)
    s = (np.arange(n_sub) + 0.5) / n_sub
    mid = p[:, None, :] + (q - p)[:, None, :] * s[None, :, None]
    mid = mid.reshape(-1, 2)
    seg_len = np.linalg.norm(q - p, axis=1)
    ds = np.repeat(seg_len / n_sub, n_sub)
    tt = np.repeat(t, n_sub)
    direction = np.repeat((q - p) / seg_len[:, None], n_sub, axis=0)

    dA = tt * ds
    area = dA.sum()
    x_c, z_c = (mid * dA[:, None]).sum(axis=0) / area
    # each piece is a thin strip of length ds along `direction`: own inertia ds^2/12
    dx = mid[:, 0] - x_c
    dz = mid[:, 1] - z_c
    own = dA * ds**2 / 12.0
    I_xx = np.sum(dA * dz**2 + own * direction[:, 1] ** 2)
    I_zz = np.sum(dA * dx**2 + own * direction[:, 0] ** 2)
    I_xz = np.sum(dA * dx * dz + own * direction[:, 0] * direction[:, 1])
    enclosed = 0.5 * np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1])
    ds_over_t = np.sum(seg_len / t)
    J = 4.0 * enclosed**2 / ds_over_t

    # Shear centre (Megson ch. 16): unit vertical shear S_z = 1 with the cut at
    # the first vertex, open-section flow q_b, closing flow q_0 for zero twist,
    # then moment equivalence about the origin.
    det = I_xx * I_zz - I_xz**2
    qb_rate = -(I_zz * dz - I_xz * dx) / det * dA  # dq_b per piece for S_z = 1
    qb = np.cumsum(qb_rate) - 0.5 * qb_rate
    q0 = -np.sum(qb * ds / tt) / ds_over_t
    flow = qb + q0
    force = flow[:, None] * ds[:, None] * direction
    moment = np.sum(mid[:, 0] * force[:, 1] - mid[:, 1] * force[:, 0])
    x_sc = moment / np.sum(force[:, 1])
    return CellProperties(
        area=float(area),
        x_c=float(x_c),
        z_c=float(z_c),
        I_xx=float(I_xx),
        I_zz=float(I_zz),
        I_xz=float(I_xz),
        enclosed_area=float(abs(enclosed)),
        ds_over_t=float(ds_over_t),
        torsion_constant=float(J),
        x_sc=float(x_sc),
        min_thickness=float(t.min()),
    )


CELL_FIELDS: tuple[str, ...] = (
    "area", "x_c", "z_c", "I_xx", "I_zz", "I_xz", "enclosed_area", "ds_over_t",
    "torsion_constant", "x_sc", "min_thickness",
)


@njit(cache=True)
def cell_kernel(px, pz, t, n_sub, out):
    """:func:`cell_properties` of one cell, compiled: the same sub-division and sums.

    ``px``, ``pz`` (n,) are the vertices, ``t`` (n,) the wall thicknesses;
    ``out`` (11,) receives the fields in the order of :data:`CELL_FIELDS`.
    """
    n = px.size
    n_pieces = n * n_sub
    mx = np.empty(n_pieces)
    mz = np.empty(n_pieces)
    ds = np.empty(n_pieces)
    tt = np.empty(n_pieces)
    ux = np.empty(n_pieces)
    uz = np.empty(n_pieces)
    ds_over_t = 0.0
    enclosed = 0.0
    for i in range(n):
        j = (i + 1) % n
        dx, dz = px[j] - px[i], pz[j] - pz[i]
        length = np.sqrt(dx * dx + dz * dz)
        ds_over_t += length / t[i]
        enclosed += 0.5 * (px[i] * pz[j] - px[j] * pz[i])
        for k in range(n_sub):
            s = (k + 0.5) / n_sub
            p = i * n_sub + k
            mx[p] = px[i] + dx * s
            mz[p] = pz[i] + dz * s
            ds[p] = length / n_sub
            tt[p] = t[i]
            ux[p] = dx / length
            uz[p] = dz / length
    dA = tt * ds
    area = dA.sum()
    x_c = (mx * dA).sum() / area
    z_c = (mz * dA).sum() / area
    rx = mx - x_c
    rz = mz - z_c
    own = dA * ds**2 / 12.0
    I_xx = np.sum(dA * rz**2 + own * uz**2)
    I_zz = np.sum(dA * rx**2 + own * ux**2)
    I_xz = np.sum(dA * rx * rz + own * ux * uz)
    # shear centre: unit vertical shear, cut at the first vertex (cell_properties)
    det = I_xx * I_zz - I_xz**2
    qb_rate = -(I_zz * rz - I_xz * rx) / det * dA
    qb = np.cumsum(qb_rate) - 0.5 * qb_rate
    q0 = -np.sum(qb * ds / tt) / ds_over_t
    flow = qb + q0
    fx = flow * ds * ux
    fz = flow * ds * uz
    moment = np.sum(mx * fz - mz * fx)
    out[0] = area
    out[1] = x_c
    out[2] = z_c
    out[3] = I_xx
    out[4] = I_zz
    out[5] = I_xz
    out[6] = abs(enclosed)
    out[7] = ds_over_t
    out[8] = 4.0 * enclosed**2 / ds_over_t
    out[9] = moment / np.sum(fz)
    out[10] = t.min()
