"""Blade cross-section of the paper's Fig. 2, with the parts that are not design variables.

The structural member is an aluminium box spar between the vertical walls at
x1 = 65.4 mm and x2 = 111.6 mm from the leading edge (Glaz, Friedmann & Liu,
AIAA 2008-2178, Fig. 2 and Table 2): top and bottom walls of thickness t1,
front wall t2, rear wall t3, of height h equal to the local depth of the
NACA 00xx section at the walls (or a fixed ``spar_height``). The rest of the
airfoil is filled with filler (rho = 237.4 kg/m^3, no stiffness). The
non-structural design mass m_ns sits at the shear centre.

The parts of a real blade that are not design variables (skin with its
closed nose cell, leading-edge nose with erosion strip and balance mass,
trailing-edge strip) are one fixed contribution added to every section:
axial stiffness at its own tension centroid, bending and torsional
stiffness with its own shear centre, mass at a chordwise position and its
own polar inertia. Lag bending is about the tension centroid of the box and
the fixed parts together (each adds the parallel-axis term EA d^2); the
elastic axis is the shear centre of the two sharing the vertical shear in
proportion to their flap stiffness. The defaults are chosen so that the
design variables reach the frequencies of the paper's optimized designs
with every design trimmable (docs/structure.md); the baseline blade is its
own property set (:mod:`simulator.structure.baseline`).

Coordinates: x chordwise aft from the leading edge, z up, m. Flap bending is
about the horizontal (x) axis, lag bending about the vertical axis.

References
----------
Abbott & von Doenhoff, *Theory of Wing Sections*, Dover 1959, sec. 6.4
(NACA four-digit thickness distribution). Megson, *Aircraft Structures*,
2007 (thin-walled sections; see :mod:`simulator.structure.thin_walled`).
"""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numba import njit

from simulator.errors import InputError
from simulator.structure.thin_walled import cell_kernel, cell_properties


def naca_half_thickness(x_over_c: np.ndarray, thickness_ratio: float) -> np.ndarray:
    """Half-thickness y_t / c of a NACA four-digit symmetric section.

    Abbott & von Doenhoff (1959), eq. 6.2, closed trailing edge variant not used:
    the classical coefficients with -0.1015 (finite trailing-edge thickness).
    """
    x = np.clip(np.asarray(x_over_c, dtype=float), 0.0, 1.0)
    return 5.0 * thickness_ratio * (
        0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2 + 0.2843 * x**3 - 0.1015 * x**4
    )


@dataclass(frozen=True)
class SectionInputs:
    """Everything that defines one cross-section (SI units)."""

    chord: float
    thickness_ratio: float
    x1: float
    x2: float
    spar_height: float
    t1: float
    t2: float
    t3: float
    fixed_EI_flap: float
    fixed_EI_lag: float
    fixed_GJ: float
    fixed_EA: float
    fixed_tension_x: float
    fixed_mass: float
    fixed_mass_x: float
    fixed_polar_inertia: float
    fixed_shear_centre_x: float
    nonstructural_mass: float
    youngs_modulus: float
    poisson: float
    rho_struct: float
    rho_filler: float


@dataclass(frozen=True)
class SectionProperties:
    """Stiffness and inertia of one cross-section.

    Attributes
    ----------
    EA : float
        Axial stiffness of the box and the fixed parts, N.
    EI_flap, EI_lag : float
        Bending stiffness about the horizontal / vertical centroidal axes, N m^2.
    GJ : float
        Torsional stiffness (Bredt-Batho box plus the fixed parts), N m^2.
    mass : float
        Mass per unit length, kg/m.
    x_cg, x_ea, x_tc : float
        Chordwise positions of the centre of mass, of the elastic axis (shear
        centre of the box and the fixed parts together) and of the tension
        centroid of the box, m from the leading edge.
    mass_inertia_flap : float
        Mass moment of inertia per length about the chord line (sum m z^2), kg m.
    mass_inertia_lag : float
        Mass moment of inertia per length about the vertical axis through the
        elastic axis (sum m (x - x_ea)^2), kg m.
    polar_inertia : float
        Sum of the two, about the elastic axis, kg m.
    spar_height : float
        Depth h of the box spar, m.
    fibre_x, fibre_z : tuple of float
        Corners of the box spar relative to the elastic axis, m (where the
        bending stress is largest in the structural member).
    torsion_shear_per_twist_rate : float
        Largest torsional shear stress in the box walls per unit twist rate,
        Pa m (tau = this * dphi/dx).
    """

    EA: float
    EI_flap: float
    EI_lag: float
    GJ: float
    mass: float
    x_cg: float
    x_ea: float
    x_tc: float
    mass_inertia_flap: float
    mass_inertia_lag: float
    polar_inertia: float
    spar_height: float
    fibre_x: tuple[float, float, float, float]
    fibre_z: tuple[float, float, float, float]
    torsion_shear_per_twist_rate: float


def section_properties(s: SectionInputs) -> SectionProperties:
    """Stiffness and inertia of the section of the paper's Fig. 2.

    Raises
    ------
    InputError
        When the walls do not fit in the section (``t1`` walls thicker than
        half the depth, ``t2 + t3`` wider than the spar).
    """
    c = s.chord
    h1 = 2.0 * c * float(naca_half_thickness(s.x1 / c, s.thickness_ratio))
    h2 = 2.0 * c * float(naca_half_thickness(s.x2 / c, s.thickness_ratio))
    h = s.spar_height if s.spar_height > 0 else min(h1, h2)
    width = s.x2 - s.x1
    if 2.0 * s.t1 >= h:
        raise InputError(
            "t1", f"walls of {s.t1 * 1e3:.2f} mm do not fit a {h * 1e3:.1f} mm deep spar"
        )
    if s.t2 + s.t3 >= width:
        raise InputError("t2", f"front and rear walls wider than the {width * 1e3:.1f} mm spar")

    # Box spar: wall mid-lines inside the outer box x1..x2, -h/2..h/2.
    zt = h / 2.0 - s.t1 / 2.0
    xf = s.x1 + s.t2 / 2.0
    xr = s.x2 - s.t3 / 2.0
    box = cell_properties(
        np.array([[xf, -zt], [xr, -zt], [xr, zt], [xf, zt]]),
        np.array([s.t1, s.t3, s.t1, s.t2]),
    )
    G = s.youngs_modulus / (2.0 * (1.0 + s.poisson))

    # Shear centre of the box and the fixed parts acting in parallel, each
    # taking a share of the vertical shear in proportion to its flap bending
    # stiffness.
    ei_box = s.youngs_modulus * box.I_xx
    x_ea = (ei_box * box.x_sc + s.fixed_EI_flap * s.fixed_shear_centre_x) / (
        ei_box + s.fixed_EI_flap
    )
    # Tension centroid (modulus-weighted centroid) of the box and the fixed
    # parts; lag bending is about the vertical axis through it, so each part
    # adds its own stiffness and the parallel-axis term EA d^2.
    ea_box = s.youngs_modulus * box.area
    x_tc = (ea_box * box.x_c + s.fixed_EA * s.fixed_tension_x) / (ea_box + s.fixed_EA)
    ei_lag = (s.youngs_modulus * box.I_zz + s.fixed_EI_lag + ea_box * (box.x_c - x_tc) ** 2
              + s.fixed_EA * (s.fixed_tension_x - x_tc) ** 2)
    # Mass: box, filler in the rest of the airfoil, fixed parts, non-structural
    # mass at the shear centre.
    xs = np.linspace(0.0, c, 801)
    half = c * naca_half_thickness(xs / c, s.thickness_ratio)
    in_box = (xs >= s.x1) & (xs <= s.x2)
    # filler strips: full depth outside the box, the gap above/below the box inside
    lo = np.where(in_box, np.minimum(h / 2.0, half), 0.0)
    strip = 2.0 * (half - lo)
    strip_z2 = 2.0 * (half**3 - lo**3) / 3.0
    filler_m = s.rho_filler * np.trapezoid(strip, xs)
    filler_mx = s.rho_filler * np.trapezoid(strip * xs, xs)
    box_m = s.rho_struct * box.area
    mass = box_m + filler_m + s.fixed_mass + s.nonstructural_mass
    x_cg = (box_m * box.x_c + filler_mx + s.fixed_mass * s.fixed_mass_x
            + s.nonstructural_mass * x_ea) / mass

    # Mass moments of inertia per length about the elastic axis: thickness-wise
    # (about the chord line) and chordwise; the fixed parts' own polar inertia
    # is counted chordwise (their material is spread along the chord).
    i_flap = s.rho_struct * box.I_xx + s.rho_filler * np.trapezoid(strip_z2, xs)
    i_lag = (
        s.rho_struct * (box.I_zz + box.area * (box.x_c - x_ea) ** 2)
        + s.rho_filler * np.trapezoid(strip * (xs - x_ea) ** 2, xs)
        + s.fixed_polar_inertia + s.fixed_mass * (s.fixed_mass_x - x_ea) ** 2
    )

    q_per_twist = 2.0 * box.enclosed_area * G / box.ds_over_t  # shear flow per dphi/dx
    corners_x = (s.x1 - x_ea, s.x2 - x_ea, s.x2 - x_ea, s.x1 - x_ea)
    corners_z = (-h / 2.0, -h / 2.0, h / 2.0, h / 2.0)
    return SectionProperties(
        EA=ea_box + s.fixed_EA,
        EI_flap=ei_box + s.fixed_EI_flap,
        EI_lag=float(ei_lag),
        GJ=G * box.torsion_constant + s.fixed_GJ,
        mass=float(mass),
        x_cg=float(x_cg),
        x_ea=float(x_ea),
        x_tc=float(x_tc),
        mass_inertia_flap=float(i_flap),
        mass_inertia_lag=float(i_lag),
        polar_inertia=float(i_flap + i_lag),
        spar_height=float(h),
        fibre_x=corners_x,
        fibre_z=corners_z,
        torsion_shear_per_twist_rate=float(q_per_twist / box.min_thickness),
    )


@lru_cache(maxsize=64)
def _filler_moments(chord: float, thickness_ratio: float, x1: float, x2: float, h: float,
                    rho: float) -> tuple[float, float, float, float]:
    """Filler mass per length, its first and second chordwise moments (kg, kg m, kg m^2
    per m) and its thickness-wise inertia (kg m), with the strips of
    :func:`section_properties`."""
    xs = np.linspace(0.0, chord, 801)
    half = chord * naca_half_thickness(xs / chord, thickness_ratio)
    in_box = (xs >= x1) & (xs <= x2)
    lo = np.where(in_box, np.minimum(h / 2.0, half), 0.0)
    strip = 2.0 * (half - lo)
    strip_z2 = 2.0 * (half**3 - lo**3) / 3.0
    return (rho * float(np.trapezoid(strip, xs)), rho * float(np.trapezoid(strip * xs, xs)),
            rho * float(np.trapezoid(strip * xs**2, xs)), rho * float(np.trapezoid(strip_z2, xs)))


def section_properties_batch(template: SectionInputs, t1: np.ndarray, t2: np.ndarray,
                             t3: np.ndarray, nonstructural_mass: np.ndarray) -> dict:
    """The stiffness and inertia of :func:`section_properties` for many walls at once.

    Parameters
    ----------
    template : SectionInputs
        Geometry, materials and fixed parts (its own walls and m_ns are ignored).
    t1, t2, t3 : array (N,)
        Wall thicknesses, m.
    nonstructural_mass : array (N,)
        m_ns at the shear centre, kg/m.

    Returns
    -------
    dict
        ``EA``, ``EI_flap``, ``EI_lag``, ``GJ``, ``mass``, ``x_cg``, ``x_ea``,
        ``mass_inertia_flap``, ``mass_inertia_lag``, ``polar_inertia``, arrays (N,).

    Raises
    ------
    InputError
        When some walls do not fit in the section (as :func:`section_properties`).
    """
    t1, t2, t3 = (np.ascontiguousarray(t, dtype=float) for t in (t1, t2, t3))
    h, width, material, fixed, filler = _batch_constants(template)
    if np.any(2.0 * t1 >= h):
        raise InputError(
            "t1", f"walls of {t1.max() * 1e3:.2f} mm do not fit a {h * 1e3:.1f} mm deep spar"
        )
    if np.any(t2 + t3 >= width):
        raise InputError("t2", f"front and rear walls wider than the {width * 1e3:.1f} mm spar")
    ns = np.ascontiguousarray(np.broadcast_to(np.asarray(nonstructural_mass, dtype=float),
                                              t1.shape))
    out = np.empty((t1.size, len(_BATCH_FIELDS)))
    _box_sections(t1, t2, t3, ns, template.x1, template.x2, h, material, fixed, filler, out)
    return dict(zip(_BATCH_FIELDS, out.T, strict=True))


@lru_cache(maxsize=64)
def _batch_constants(s: SectionInputs) -> tuple:
    """Spar depth and width, and the constants of :func:`_box_sections`, of a template."""
    c = s.chord
    h1 = 2.0 * c * float(naca_half_thickness(s.x1 / c, s.thickness_ratio))
    h2 = 2.0 * c * float(naca_half_thickness(s.x2 / c, s.thickness_ratio))
    h = s.spar_height if s.spar_height > 0 else min(h1, h2)
    E = s.youngs_modulus
    material = np.array([E, E / (2.0 * (1.0 + s.poisson)), s.rho_struct, s.fixed_GJ])
    fixed = np.array([s.fixed_EI_flap, s.fixed_shear_centre_x, s.fixed_EA, s.fixed_tension_x,
                      s.fixed_EI_lag, s.fixed_mass, s.fixed_mass_x, s.fixed_polar_inertia])
    filler = np.array(_filler_moments(c, s.thickness_ratio, s.x1, s.x2, h, s.rho_filler))
    return h, s.x2 - s.x1, material, fixed, filler


_BATCH_FIELDS = ("EA", "EI_flap", "EI_lag", "GJ", "mass", "x_cg", "x_ea", "mass_inertia_flap",
                 "mass_inertia_lag", "polar_inertia")


@njit(cache=True)
def _box_sections(t1, t2, t3, ns, x1, x2, h, material, fixed, filler, out):
    """The formulas of :func:`section_properties` for each row of walls, compiled.

    ``material``: E, G, rho_struct, fixed GJ; ``fixed``: EI_flap, shear centre,
    EA, tension centroid, EI_lag, mass, mass position and polar inertia of the
    fixed parts; ``filler``: the moments of :func:`_filler_moments`.
    """
    E, G, rho, gj_fixed = material[0], material[1], material[2], material[3]
    ei_f, x_sf, ea_f, x_tf, eil_f, m_f, x_mf, ip_f = (
        fixed[0], fixed[1], fixed[2], fixed[3], fixed[4], fixed[5], fixed[6], fixed[7])
    f0, f1, f2, fz = filler[0], filler[1], filler[2], filler[3]
    px = np.empty(4)
    pz = np.empty(4)
    tw = np.empty(4)
    box = np.empty(11)
    for i in range(t1.size):
        zt = h / 2.0 - t1[i] / 2.0
        xf = x1 + t2[i] / 2.0
        xr = x2 - t3[i] / 2.0
        px[0], px[1], px[2], px[3] = xf, xr, xr, xf
        pz[0], pz[1], pz[2], pz[3] = -zt, -zt, zt, zt
        tw[0], tw[1], tw[2], tw[3] = t1[i], t3[i], t1[i], t2[i]
        cell_kernel(px, pz, tw, 40, box)
        area, x_c, I_xx, I_zz, J, x_sc = box[0], box[1], box[3], box[4], box[8], box[9]
        ei_box = E * I_xx
        x_ea = (ei_box * x_sc + ei_f * x_sf) / (ei_box + ei_f)
        ea_box = E * area
        x_tc = (ea_box * x_c + ea_f * x_tf) / (ea_box + ea_f)
        ei_lag = (E * I_zz + eil_f + ea_box * (x_c - x_tc) ** 2 + ea_f * (x_tf - x_tc) ** 2)
        box_m = rho * area
        mass = box_m + f0 + m_f + ns[i]
        x_cg = (box_m * x_c + f1 + m_f * x_mf + ns[i] * x_ea) / mass
        i_flap = rho * I_xx + fz
        i_lag = (rho * (I_zz + area * (x_c - x_ea) ** 2) + (f2 - 2.0 * x_ea * f1 + x_ea**2 * f0)
                 + ip_f + m_f * (x_mf - x_ea) ** 2)
        out[i, 0] = ea_box + ea_f
        out[i, 1] = ei_box + ei_f
        out[i, 2] = ei_lag
        out[i, 3] = G * J + gj_fixed
        out[i, 4] = mass
        out[i, 5] = x_cg
        out[i, 6] = x_ea
        out[i, 7] = i_flap
        out[i, 8] = i_lag
        out[i, 9] = i_flap + i_lag
