"""Rotating frequencies of many parametric designs at once (the cheap-constraint path).

The same model as :func:`simulator.structure.modes.blade_modes` (the section of
:mod:`~simulator.structure.section`, the beam of :mod:`~simulator.structure.beam`,
the mode selection of :mod:`~simulator.structure.modes`), arranged for speed:

* every design of a configuration shares one finite-element mesh (nodes at
  the edges of the constant-section intervals, :func:`~simulator.structure.
  blade.interval_edges`), so the quadrature points, the shape functions and
  their weighted products are computed once per configuration and cached,
  with the baseline blade's sections and I_P0;
* the properties are constant on each interval, so each term of the mass and
  stiffness matrices is a sparse linear map from the values at the quadrature
  points to the matrix entries (kept in coordinate form); the centrifugal
  tension and the rotor polar inertia are linear in the interval masses,
  with the reference path's own quadrature;
* the thin-walled sections (:func:`~simulator.structure.section.
  section_properties_batch`), the coefficients at the quadrature points, the
  assembly, the two eigenproblems (flap-lag-torsion and axial, each by the
  Cholesky reduction and Rayleigh quotients of :func:`~simulator.structure.
  beam.generalized_eigh`), the family of each mode and the retained set are
  compiled (numba) loops over the designs, so that one design costs little
  more than its two LAPACK eigenproblems.

Only the frequencies and the mode identities are produced (no mode shapes).
The results agree with the reference path to rounding
(``tests/simulator/test_fast_modal.py``)."""

from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import sparse

from simulator.config import Config
from simulator.design import ALL_VARIABLES, STRUCTURAL_NAMES, WALL_NAMES
from simulator.errors import InputError
from simulator.structure.baseline import M0, baseline_stations
from simulator.structure.beam import (
    DOF_PER_NODE,
    _element_dofs,
    _quadrature,
    element_nodes,
    hermite,
    lagrange2,
)
from simulator.structure.blade import NS_MASS_START, interval_edges, section_template
from simulator.structure.modes import PAPER_MODE_SET
from simulator.structure.section import SectionInputs, section_properties_batch

FAMILIES = ("flap", "lag", "torsion", "axial")
_IW, _IV, _IP, _IU = range(0, 4), range(4, 8), range(8, 11), range(11, 14)
# (name, matrix, rows, columns, basis a, basis b, coupling: add the transpose)
_TERMS = (
    ("kvv_bend", "K", _IV, _IV, "H2", "H2", False),
    ("kww_bend", "K", _IW, _IW, "H2", "H2", False),
    ("kvw_bend", "K", _IV, _IW, "H2", "H2", True),
    ("kpp_gj", "K", _IP, _IP, "P1", "P1", False),
    ("kuu_ea", "K", _IU, _IU, "P1", "P1", False),
    ("kww_t", "K", _IW, _IW, "H1", "H1", False),
    ("kvv_t", "K", _IV, _IV, "H1", "H1", False),
    ("kvv_soft", "K", _IV, _IV, "H", "H", False),
    ("kuu_soft", "K", _IU, _IU, "P", "P", False),
    ("kpp_prop", "K", _IP, _IP, "P", "P", False),
    ("kwp", "K", _IW, _IP, "H1", "P", True),
    ("kvp_1", "K", _IV, _IP, "H1", "P", True),
    ("kvp_2", "K", _IV, _IP, "H", "P", True),
    ("mww", "M", _IW, _IW, "H", "H", False),
    ("mvv", "M", _IV, _IV, "H", "H", False),
    ("muu", "M", _IU, _IU, "P", "P", False),
    ("mpp", "M", _IP, _IP, "P", "P", False),
    ("mwp", "M", _IW, _IP, "H", "P", True),
    ("mvp", "M", _IV, _IP, "H", "P", True),
)


@dataclass(frozen=True)
class ModalMesh:
    """What all parametric designs of one configuration share.

    Attributes
    ----------
    edges : array (n_int + 1,)
        Interval ends, m.
    x : array (n_q,)
        Quadrature points, m.
    interval : array (n_q,) of int
        Interval of each quadrature point.
    tension : array (n_q, n_int)
        Centrifugal tension at the points per unit Omega^2 and unit mass of
        each interval, N s^2 / (kg/m).
    polar_weights : array (n_int,)
        Integral of r^2 dr over each interval with the reference quadrature, m^3.
    stiffness_map, mass_map : tuple of arrays (entry, column, value)
        Map from the coefficients of the stiffness (mass) terms at the points,
        stacked term after term in the order of ``_TERMS`` (the columns), to
        the entries of the flattened matrix (n_free^2): entry += value *
        coefficient[column], in coordinate form.
    family : array (n_free,) of str
        Family of each free dof.
    family_id : array (n_free,) of int
        Its index in :data:`FAMILIES`.
    blocks : tuple of two int arrays
        The free dofs of the flap-lag-torsion problem and of the axial one.
    segment, in_fitting, carries_ns : arrays (n_int,)
        Design segment (1-4), inside the root fitting, outboard of 0.68 R.
    wall_columns : array (3, n_int) of int
        Column of ``X`` holding t1, t2, t3 on each interval.
    twist_columns, twist_basis : arrays (2,), (3, n_int + 1)
        Columns of theta_1 and theta_2 in ``X``, and the weights of theta_0,
        theta_1, theta_2 in the pretwist at the interval ends.
    baseline : dict
        Section values of the baseline blade on each interval (without m_ns),
        arrays (n_int,), the names of :func:`interval_properties`.
    baseline_polar_inertia : float
        I_P0, the rotor polar inertia of the baseline design, kg m^2.
    section : SectionInputs
        Geometry, materials and fixed parts of the design section.
    """

    edges: np.ndarray
    x: np.ndarray
    interval: np.ndarray
    tension: np.ndarray
    polar_weights: np.ndarray
    stiffness_map: tuple[np.ndarray, np.ndarray, np.ndarray]
    mass_map: tuple[np.ndarray, np.ndarray, np.ndarray]
    family: np.ndarray
    family_id: np.ndarray
    blocks: tuple[np.ndarray, np.ndarray]
    segment: np.ndarray
    in_fitting: np.ndarray
    carries_ns: np.ndarray
    wall_columns: np.ndarray
    twist_columns: np.ndarray
    twist_basis: np.ndarray
    baseline: dict
    baseline_polar_inertia: float
    section: SectionInputs


_MESHES: dict[str, ModalMesh] = {}
_COLUMN = {name: i for i, name in enumerate(STRUCTURAL_NAMES)}
_WALL_COLUMNS = [_COLUMN[w] for w in WALL_NAMES]
_BASELINE_WALLS = np.array([ALL_VARIABLES[w].baseline for w in WALL_NAMES])
_BY_IDENTITY: dict[int, tuple[Config, ModalMesh]] = {}


def _stations(edges_m: np.ndarray) -> np.ndarray:
    """Property stations of piecewise-constant data: each interior edge twice."""
    return np.repeat(edges_m, 2)[1:-1]


def _unit_masses(n_int: int) -> np.ndarray:
    """Station values (2 n_int,) of a unit mass on each interval, one row per interval."""
    return np.repeat(np.eye(n_int), 2, axis=1)


def _build_mesh(config: Config) -> ModalMesh:
    R = config.rotor.radius
    frac = np.array(interval_edges(config))
    edges = frac * R
    n_int = len(edges) - 1
    breakpoints = tuple(edges)
    nodes = element_nodes(edges[0], edges[-1], config.numerics.elements, breakpoints)
    n_nodes = len(nodes)
    n_dof = DOF_PER_NODE * n_nodes + 2 * (n_nodes - 1)
    free_of = np.full(n_dof, -1)
    free_of[DOF_PER_NODE:] = np.arange(n_dof - DOF_PER_NODE)
    n_free = n_dof - DOF_PER_NODE

    xs, ws, es = [], [], []
    for e in range(n_nodes - 1):
        x, w = _quadrature(nodes[e], nodes[e + 1], breakpoints)
        xs.append(x)
        ws.append(w)
        es.append(np.full(x.size, e))
    x, w, elem = np.concatenate(xs), np.concatenate(ws), np.concatenate(es)
    interval = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, n_int - 1)

    basis = {k: np.zeros((x.size, 4 if k.startswith("H") else 3)) for k in
             ("H", "H1", "H2", "P", "P1")}
    for e in range(n_nodes - 1):
        sel = elem == e
        L = nodes[e + 1] - nodes[e]
        xi = (x[sel] - nodes[e]) / L
        H, H1, H2 = hermite(xi, L)
        P, P1 = lagrange2(xi, L)
        for k, v in (("H", H), ("H1", H1), ("H2", H2), ("P", P), ("P1", P1)):
            basis[k][sel] = v.T
    dofs = np.array([_element_dofs(e, n_nodes) for e in range(n_nodes - 1)])

    terms = {}
    for name, _, rows, cols, a, b, coupling in _TERMS:
        ri, ci, q_idx, vals = [], [], [], []
        la, lb = list(rows), list(cols)
        for q in range(x.size):
            d = dofs[elem[q]]
            block = w[q] * np.outer(basis[a][q], basis[b][q])
            gi, gj = free_of[d[la]], free_of[d[lb]]
            for i in range(len(la)):
                for j in range(len(lb)):
                    if gi[i] < 0 or gj[j] < 0:
                        continue
                    ri.append(gi[i])
                    ci.append(gj[j])
                    q_idx.append(q)
                    vals.append(block[i, j])
                    if coupling:
                        ri.append(gj[j])
                        ci.append(gi[i])
                        q_idx.append(q)
                        vals.append(block[i, j])
        flat = np.array(ri) * n_free + np.array(ci)
        terms[name] = sparse.csr_matrix((vals, (flat, q_idx)), shape=(n_free * n_free, x.size))

    # tension and polar inertia: the reference quadratures, linear in the interval masses
    stations = _stations(edges)
    grid = np.unique(np.concatenate([np.linspace(edges[0], edges[-1], 1201), edges]))
    unit = _unit_masses(n_int)
    tension = np.empty((x.size, n_int))
    polar = np.empty(n_int)
    xp = np.linspace(edges[0], edges[-1], 2001)
    for i in range(n_int):
        f = np.interp(grid, stations, unit[i]) * grid
        seg = 0.5 * (f[1:] + f[:-1]) * np.diff(grid)
        from_tip = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])
        tension[:, i] = np.interp(x, grid, from_tip)
        polar[i] = np.trapezoid(np.interp(xp, stations, unit[i]) * xp**2, xp)

    family = np.empty(n_dof, dtype=object)
    end = DOF_PER_NODE * n_nodes
    family[:end] = np.tile(["flap", "flap", "lag", "lag", "torsion", "axial"], n_nodes)
    family[end::2] = "torsion"
    family[end + 1::2] = "axial"
    mid = 0.5 * (frac[:-1] + frac[1:])
    fit = max(config.blade.root_fitting, config.rotor.hub_offset)
    family = family[DOF_PER_NODE:].astype(str)
    family_id = np.array([FAMILIES.index(f) for f in family])
    segment = 1 + np.minimum((mid / 0.25).astype(int), 3)
    col = _COLUMN
    base = baseline_stations(config)
    rows = [next(v for lo, hi, v in base["rows"] if lo <= m <= hi) for m in mid]
    baseline = {name: np.array([row[name] for row in rows]) for name in
                ("mass", "EI_flap", "EI_lag", "GJ", "EA", "polar_inertia", "cg_offset")}
    baseline["dI"] = np.array([row["mass_inertia_lag"] - row["mass_inertia_flap"]
                               for row in rows])
    return ModalMesh(
        edges=edges, x=x, interval=interval, tension=tension, polar_weights=polar,
        stiffness_map=_coordinates(sparse.hstack([terms[t[0]] for t in _TERMS if t[1] == "K"])),
        mass_map=_coordinates(sparse.hstack([terms[t[0]] for t in _TERMS if t[1] == "M"])),
        family=family, family_id=family_id,
        blocks=(np.flatnonzero(family != "axial"), np.flatnonzero(family == "axial")),
        segment=segment, in_fitting=mid < fit, carries_ns=mid >= NS_MASS_START,
        wall_columns=np.array([[col[f"{w}_{g}"] for g in segment] for w in ("t1", "t2", "t3")]),
        twist_columns=np.array([col["theta1_deg"], col["theta2_deg"]]),
        twist_basis=np.array([np.interp(frac, [0.0, 0.5, 1.0], row) for row in np.eye(3)]),
        baseline=baseline,
        baseline_polar_inertia=config.rotor.n_blades * float(baseline["mass"] @ polar),
        section=section_template(config),
    )


def _coordinates(matrix: sparse.spmatrix) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    coo = sparse.coo_matrix(matrix)
    coo.sum_duplicates()
    return coo.row.astype(np.int64), coo.col.astype(np.int64), coo.data.astype(float)


def modal_mesh(config: Config) -> ModalMesh:
    """The cached :class:`ModalMesh` of ``config`` (parametric blades only).

    Cached by the configuration's contents, and by the object itself (a
    configuration is immutable) so that repeated calls skip serializing it.
    """
    hit = _BY_IDENTITY.get(id(config))
    if hit is not None and hit[0] is config:
        return hit[1]
    key = config.model_dump_json()
    mesh = _MESHES.get(key)
    if mesh is None:
        mesh = _MESHES[key] = _build_mesh(config)
    if len(_BY_IDENTITY) > 64:
        _BY_IDENTITY.clear()
    _BY_IDENTITY[id(config)] = (config, mesh)
    return mesh


def design_matrix(designs) -> np.ndarray:
    """Designs as an array (n, 15) in the order of :data:`~simulator.design.STRUCTURAL_NAMES`.

    ``designs`` is an array of that shape or a list of complete design dicts.
    """
    if isinstance(designs, np.ndarray):
        X = np.atleast_2d(np.asarray(designs, dtype=float))
    else:
        X = np.array([[d[n] for n in STRUCTURAL_NAMES] for d in designs], dtype=float)
    if X.ndim != 2 or X.shape[1] != len(STRUCTURAL_NAMES):
        raise InputError("designs", f"needs {len(STRUCTURAL_NAMES)} columns {STRUCTURAL_NAMES}")
    return X


def interval_properties(config: Config, X: np.ndarray) -> dict:
    """Section values of every design (rows of ``X``) on every interval, arrays (n, n_int).

    Designs whose walls are all at their baseline values are the baseline
    blade (:mod:`simulator.structure.baseline`), as in
    :func:`~simulator.structure.blade.blade_properties`.
    """
    mesh = modal_mesh(config)
    n, n_int = X.shape[0], mesh.segment.size
    t1, t2, t3 = (X[:, c] * 1e-3 for c in mesh.wall_columns)
    ns = np.where(mesh.carries_ns[None, :], X[:, [_COLUMN["mns"]]] * M0, 0.0)
    is_base = np.all(X[:, _WALL_COLUMNS] == _BASELINE_WALLS, axis=1)

    box = ~is_base
    if box.all():
        out = _box_intervals(config, t1, t2, t3, ns)
    else:
        out = {k: np.broadcast_to(v, (n, n_int)).copy() for k, v in mesh.baseline.items()}
        out["mass"] = out["mass"] + ns
        if box.any():
            for k, v in _box_intervals(config, t1[box], t2[box], t3[box], ns[box]).items():
                out[k][box] = v
    return out


def _box_intervals(config: Config, t1, t2, t3, ns) -> dict:
    """:func:`interval_properties` of box designs: walls and m_ns (n, n_int), m, kg/m."""
    mesh = modal_mesh(config)
    try:
        p = section_properties_batch(mesh.section, t1.ravel(), t2.ravel(), t3.ravel(),
                                     ns.ravel())
    except InputError as err:
        raise InputError(f"{err.field}_*", err.message) from None
    k = np.where(mesh.in_fitting, config.blade.root_fitting_stiffness, 1.0)
    return {
        "mass": p["mass"].reshape(t1.shape),
        "EI_flap": k * p["EI_flap"].reshape(t1.shape),
        "EI_lag": k * p["EI_lag"].reshape(t1.shape),
        "GJ": k * p["GJ"].reshape(t1.shape),
        "EA": p["EA"].reshape(t1.shape),
        "polar_inertia": p["polar_inertia"].reshape(t1.shape),
        "dI": (p["mass_inertia_lag"] - p["mass_inertia_flap"]).reshape(t1.shape),
        "cg_offset": (p["x_ea"] - p["x_cg"]).reshape(t1.shape),
    }


@dataclass(frozen=True)
class ModalFrequencies:
    """Retained rotating frequencies of many designs.

    Attributes
    ----------
    per_rev : array (n, n_modes)
        Frequencies / Omega, ascending in each row.
    kind : array (n, n_modes) of str
        "flap", "lag", "torsion" or "axial".
    index : array (n, n_modes) of int
        1-based index within the kind.
    mass : array (n, n_int)
        Mass per length on each interval, kg/m.
    """

    per_rev: np.ndarray
    kind: np.ndarray
    index: np.ndarray
    mass: np.ndarray

    def frequency(self, kind: str, index: int = 1) -> np.ndarray:
        """Frequency of e.g. the 1st lag mode of every design, per rev (NaN if not retained)."""
        hit = (self.kind == kind) & (self.index == index)
        out = np.full(self.per_rev.shape[0], np.nan)
        rows, cols = np.nonzero(hit)
        out[rows] = self.per_rev[rows, cols]
        return out


# the interval properties handed to the compiled kernels, in this order
_PROPERTIES = ("mass", "EI_flap", "EI_lag", "GJ", "EA", "polar_inertia", "dI", "cg_offset")


@njit(cache=True)
def _coefficients(P, theta_edges, x, interval, edges, tension, O2, ck, cm):
    """Coefficients of the stiffness and mass terms at the quadrature points.

    ``P`` (n, 8, n_int) holds the interval values of :data:`_PROPERTIES`,
    ``theta_edges`` (n, n_int + 1) the pretwist at the interval ends (linear
    in between, as the reference interpolation). ``ck`` (n, 13 n_q) and
    ``cm`` (n, 6 n_q) receive the coefficients, term after term in the order
    of the stiffness and mass terms of ``_TERMS``.
    """
    n_q = x.size
    for d in range(P.shape[0]):
        for q in range(n_q):
            i = interval[q]
            T = 0.0
            for k in range(P.shape[2]):
                T += P[d, 0, k] * tension[q, k]
            T *= O2
            ta, tb = theta_edges[d, i], theta_edges[d, i + 1]
            th = ta + (x[q] - edges[i]) / (edges[i + 1] - edges[i]) * (tb - ta)
            c, s = np.cos(th), np.sin(th)
            m, EIf, EIl, GJ, EA, Ith, dI, eg = (P[d, 0, i], P[d, 1, i], P[d, 2, i], P[d, 3, i],
                                                P[d, 4, i], P[d, 5, i], P[d, 6, i], P[d, 7, i])
            stiffness = (
                EIl * c**2 + EIf * s**2,  # kvv_bend
                EIf * c**2 + EIl * s**2,  # kww_bend
                (EIl - EIf) * s * c,  # kvw_bend
                GJ,  # kpp_gj
                EA,  # kuu_ea
                T,  # kww_t
                T,  # kvv_t
                -m * O2,  # kvv_soft
                -m * O2,  # kuu_soft
                O2 * dI * np.cos(2.0 * th),  # kpp_prop
                m * O2 * x[q] * eg * c,  # kwp
                -m * O2 * x[q] * eg * s,  # kvp_1
                m * O2 * eg * s,  # kvp_2
            )
            for t in range(13):
                ck[d, t * n_q + q] = stiffness[t]
            mass = (m, m, m, Ith, m * eg * c, -m * eg * s)  # mww mvv muu mpp mwp mvp
            for t in range(6):
                cm[d, t * n_q + q] = mass[t]


@njit(cache=True)
def _apply_map(entry, column, value, coefficients, n_free):
    """The matrix (n_free, n_free) of one design from its stacked term coefficients."""
    flat = np.zeros(n_free * n_free)
    for i in range(entry.size):
        flat[entry[i]] += value[i] * coefficients[column[i]]
    return flat.reshape(n_free, n_free)


@njit(cache=True)
def _block_eigh(K, M, dofs):
    """Eigenvalues and vectors of the block ``dofs`` of K x = lambda M x.

    The algorithm of :func:`~simulator.structure.beam.generalized_eigh`
    (Cholesky reduction, then the Rayleigh quotient of each vector), compiled.
    """
    n = dofs.size
    Kb = np.empty((n, n))
    Mb = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            Kb[i, j] = K[dofs[i], dofs[j]]
            Mb[i, j] = M[dofs[i], dofs[j]]
    L_inv = np.linalg.inv(np.linalg.cholesky(Mb))
    L_inv_t = np.ascontiguousarray(L_inv.T)
    A = L_inv @ Kb @ L_inv_t
    A = 0.5 * (A + A.T)
    _, Z = np.linalg.eigh(A)
    V = L_inv_t @ Z
    KV = Kb @ V
    MV = Mb @ V
    lam = np.empty(n)
    for j in range(n):
        lam[j] = np.sum(V[:, j] * KV[:, j]) / np.sum(V[:, j] * MV[:, j])
    return lam, V, Mb


@njit(cache=True)
def _modes_kernel(ck, cm, k_map, m_map, n_free, dofs, axial_dofs, family_id, n_families):
    """Eigenvalues (n, n_free) of every design, the flap-lag-torsion block first, and
    the family of each mode (the family holding most of its kinetic energy)."""
    n = ck.shape[0]
    n_a = dofs.size
    lam = np.empty((n, n_free))
    fam = np.empty((n, n_free), dtype=np.int64)
    block_family = family_id[dofs]
    for d in range(n):
        K = _apply_map(k_map[0], k_map[1], k_map[2], ck[d], n_free)
        M = _apply_map(m_map[0], m_map[1], m_map[2], cm[d], n_free)
        lam_a, V, Mb = _block_eigh(K, M, dofs)
        for j in range(n_a):
            energy = np.zeros(n_families)
            for i in range(n_a):
                for k in range(n_a):
                    if block_family[i] == block_family[k]:
                        energy[block_family[i]] += V[i, j] * Mb[i, k] * V[k, j]
            lam[d, j] = lam_a[j]
            fam[d, j] = np.argmax(energy)
        lam_u, _, _ = _block_eigh(K, M, axial_dofs)
        lam[d, n_a:] = lam_u
        fam[d, n_a:] = family_id[axial_dofs[0]]
    return lam, fam


@njit(cache=True)
def _retain(lam, fam, limit, n_modes):
    """The retained modes of each design, ascending: the lowest ``limit[f]`` of each
    family ``f`` (the paper's set), or the lowest ``n_modes`` when ``limit`` is empty.

    Returns the eigenvalues, families and 1-based indices within the family,
    arrays (n, n_keep), and the number of modes found for each design (n,)
    (less than n_keep when a family has fewer modes than its limit).
    """
    n, n_all = lam.shape
    by_family = limit.size > 0
    n_keep = limit.sum() if by_family else min(n_modes, n_all)
    out_lam = np.empty((n, n_keep))
    out_fam = np.empty((n, n_keep), dtype=np.int64)
    out_index = np.empty((n, n_keep), dtype=np.int64)
    found = np.zeros(n, dtype=np.int64)
    for d in range(n):
        order = np.argsort(lam[d], kind="mergesort")
        count = np.zeros(len(FAMILIES), dtype=np.int64)
        kept = 0
        for j in order:
            f = fam[d, j]
            count[f] += 1
            if not by_family or count[f] <= limit[f]:
                out_lam[d, kept] = lam[d, j]
                out_fam[d, kept] = f
                out_index[d, kept] = count[f]
                kept += 1
                if kept == n_keep:
                    break
        found[d] = kept
    return out_lam, out_fam, out_index, found


def modal_frequencies(config: Config, designs) -> ModalFrequencies:
    """Retained rotating frequencies of ``designs`` (see :func:`design_matrix`).

    Raises
    ------
    InputError
        For a tabulated blade (one blade, no design variables: use
        :func:`~simulator.structure.modes.blade_modes`) or walls that do not fit.
    """
    if config.blade.kind != "parametric":
        raise InputError("blade.kind", "the batch modal analysis needs the parametric blade")
    X = design_matrix(designs)
    mesh = modal_mesh(config)
    props = interval_properties(config, X)
    P = np.stack([props[k] for k in _PROPERTIES], axis=1)
    theta_edges = np.radians(
        config.blade.twist_root_deg * mesh.twist_basis[0]
        + X[:, mesh.twist_columns] @ mesh.twist_basis[1:])
    n_q = mesh.x.size
    ck, cm = np.empty((X.shape[0], 13 * n_q)), np.empty((X.shape[0], 6 * n_q))
    _coefficients(P, theta_edges, mesh.x, mesh.interval, mesh.edges, mesh.tension,
                  config.rotor.omega**2, ck, cm)
    # the axial dofs couple to nothing else in this beam: two smaller problems
    lam, fam_id = _modes_kernel(ck, cm, mesh.stiffness_map, mesh.mass_map, mesh.family.size,
                                mesh.blocks[0], mesh.blocks[1], mesh.family_id, len(FAMILIES))
    n_modes = config.models.modes
    paper = n_modes == sum(n for _, n in PAPER_MODE_SET)
    limit = np.array([dict(PAPER_MODE_SET)[f] for f in FAMILIES] if paper else [], dtype=np.int64)
    lam, fam_id, index, found = _retain(lam, fam_id, limit, n_modes)
    if np.any(found < lam.shape[1]):
        raise InputError("numerics.elements", "too few beam elements for the retained modes")
    per_rev = np.sqrt(np.clip(lam, 0.0, None)) / config.rotor.omega
    return ModalFrequencies(per_rev=per_rev, kind=np.array(FAMILIES)[fam_id], index=index,
                            mass=props["mass"])


def rotor_polar_inertia_batch(config: Config, mass: np.ndarray) -> np.ndarray:
    """I_P of the rotor for interval masses ``mass`` (n, n_int), kg m^2 (paper Eq. 7)."""
    return config.rotor.n_blades * (mass @ modal_mesh(config).polar_weights)
