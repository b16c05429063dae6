"""Peters & He finite-state dynamic wake (generalised dynamic inflow).

Induced inflow (Peters & He, "Finite state induced flow models. Part II:
three-dimensional rotor disk", J. Aircraft 32(2), 1995; Peters, Boyd & He,
"Finite-state induced-flow model for rotors in hover and forward flight",
JAHS 34(4), 1989):

    lambda_i(r, psi) = sum_{m, n} phi_n^m(r) (alpha_n^m cos m psi + beta_n^m sin m psi),

m = 0 ... M (harmonics), n = m + 1, m + 3, ... <= P (``max_degree``), beta only for
m >= 1.  The states obey, in psi = Omega t,

    K d alpha / d psi + [V] [L^c(X)]^-1 alpha = tau^c / 2,
    K d beta  / d psi + [V] [L^s(X)]^-1 beta  = tau^s / 2,

with K_n^m = (2 / pi) H_n^m, [V] = diag(V_T for (n, m) = (1, 0), V otherwise) (the
nonlinear form, so the steady mean inflow obeys momentum theory; V_T and V from
:func:`simulator.inflow.disk.mass_flow` with lambda_m = sqrt(3) alpha_1^0), the
skew parameter X = tan(chi / 2), and the blade-load forcing of all N_b blades

    tau_n^0c = 1 / (2 pi) sum_q int_0^1 l_q phi_n^0 dr,
    tau_n^mc = 1 / pi sum_q int_0^1 l_q phi_n^m dr cos m psi_q,
    tau_n^ms = 1 / pi sum_q int_0^1 l_q phi_n^m dr sin m psi_q

(l_q the lift per unit span of blade q over rho (Omega R)^2 R).  Radial shapes

    phi_n^m(r) = sqrt((2n + 1) H_n^m) sum_{q = m, m+2, ..., n-1} r^q (-1)^((q-m)/2)
                 (n + q)!! / ((q - m)!! (q + m)!! (n - q - 1)!!),
    H_n^m = (n + m - 1)!! (n - m - 1)!! / ((n + m)!! (n - m)!!).

Skewed-wake matrices, row (j, r), column (n, m), l = min(r, m):

    L^c = X^m Gamma                                   for r = 0,
    L^c = (X^|m - r| + (-1)^l X^(m + r)) Gamma        for r >= 1,
    L^s = (X^|m - r| - (-1)^l X^(m + r)) Gamma,

    Gamma = 2 (-1)^((n + j - 2r) / 2) sqrt((2n + 1)(2j + 1))
            / (sqrt(H_n^m H_j^r) (n + j)(n + j + 2)((n - j)^2 - 1))          for r + m even,
    Gamma = (pi / 2) sgn(r - m) / (sqrt(H_n^m H_j^r) sqrt((2n + 1)(2j + 1)))  for r + m odd
            and |n - j| = 1, and 0 otherwise.

L is a polynomial in X of degree <= 2M; its coefficient matrices are precomputed,
so each call assembles L(X) by a small tensor product and solves two linear systems.
"""

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from simulator.errors import InputError
from simulator.inflow.disk import mass_flow, skew_parameter, trapezoid_weights
from simulator.inflow.interface import InflowKernel, Kind, PetersHeArrays


def double_factorial(k: int) -> int:
    """k!! with (-1)!! = 0!! = 1."""
    return math.prod(range(k, 0, -2)) if k > 0 else 1


def h_coefficient(n: int, m: int) -> float:
    """H_n^m = (n+m-1)!! (n-m-1)!! / ((n+m)!! (n-m)!!) (Peters & He 1995)."""
    return (
        double_factorial(n + m - 1)
        * double_factorial(n - m - 1)
        / (double_factorial(n + m) * double_factorial(n - m))
    )


def shape_coefficients(n: int, m: int) -> np.ndarray:
    """Polynomial coefficients c_q of phi_n^m(r) = sum_q c_q r^q, q = 0 ... n - 1."""
    c = np.zeros(n)
    norm = math.sqrt((2 * n + 1) * h_coefficient(n, m))
    for q in range(m, n, 2):
        c[q] = (
            norm
            * (-1) ** ((q - m) // 2)
            * double_factorial(n + q)
            / (double_factorial(q - m) * double_factorial(q + m) * double_factorial(n - q - 1))
        )
    return c


def gamma(j: int, r: int, n: int, m: int) -> float:
    """Peters-He Gamma_jn^rm: row (j, r), column (n, m)."""
    hh = math.sqrt(h_coefficient(n, m) * h_coefficient(j, r))
    if (r + m) % 2 == 0:
        sign = -1.0 if ((n + j - 2 * r) // 2) % 2 else 1.0
        return (
            2.0
            * sign
            * math.sqrt((2 * n + 1) * (2 * j + 1))
            / (hh * (n + j) * (n + j + 2) * ((n - j) ** 2 - 1))
        )
    if abs(n - j) == 1:
        return (
            (math.pi / 2.0)
            * math.copysign(1.0, r - m)
            / (hh * math.sqrt((2 * n + 1) * (2 * j + 1)))
        )
    return 0.0


def skew_coefficients(
    rows: list[tuple[int, int]], cols: list[tuple[int, int]], sine: bool
) -> np.ndarray:
    """Coefficients C[p] of L(X) = sum_p X^p C[p] for the cosine or sine family.

    Parameters
    ----------
    rows, cols : list of (n, m)
        The states of the family (row (j, r), column (n, m)).
    sine : bool
        The sine family L^s (else the cosine family L^c).

    Returns
    -------
    (2 M + 1, n_rows, n_cols) array
    """
    top = 2 * max([m for _, m in rows + cols], default=0)
    c = np.zeros((top + 1, len(rows), len(cols)))
    for a, (j, r) in enumerate(rows):
        for b, (n, m) in enumerate(cols):
            g = gamma(j, r, n, m)
            if g == 0.0:
                continue
            if r == 0:
                c[m, a, b] += g
            else:
                flip = (-1.0) ** min(r, m) * (-1.0 if sine else 1.0)
                c[abs(m - r), a, b] += g
                c[m + r, a, b] += flip * g
    return c


@njit(cache=True)
def _polyval_matrix(coefficients, X):
    n_p, n_i, n_j = coefficients.shape
    out = np.zeros((n_i, n_j))
    power = 1.0
    for p in range(n_p):
        for i in range(n_i):
            for j in range(n_j):
                out[i, j] += power * coefficients[p, i, j]
        power *= X
    return out


@njit(cache=True)
def _gauss_solve(a, b):
    """x with a x = b by Gaussian elimination with partial pivoting (``a``, ``b`` overwritten).

    For the small skewed-wake systems (n <= 15 for M = 4) this is one short
    loop, where LAPACK's solver costs more in its call than in its arithmetic
    and much more to compile.
    """
    n = b.size
    for k in range(n):
        pivot = k
        for i in range(k + 1, n):
            if abs(a[i, k]) > abs(a[pivot, k]):
                pivot = i
        if pivot != k:
            for j in range(n):
                a[k, j], a[pivot, j] = a[pivot, j], a[k, j]
            b[k], b[pivot] = b[pivot], b[k]
        for i in range(k + 1, n):
            f = a[i, k] / a[k, k]
            for j in range(k, n):
                a[i, j] -= f * a[k, j]
            b[i] -= f * b[k]
    for k in range(n - 1, -1, -1):
        total = b[k]
        for j in range(k + 1, n):
            total -= a[k, j] * b[j]
        b[k] = total / a[k, k]
    return b


@njit(cache=True)
def _harmonics(psi, cm, sm):
    """cos(m psi) and sin(m psi) for m = 0 .. len(cm) - 1 into ``cm``, ``sm``, by the
    angle-addition recurrence (one sine and one cosine)."""
    c1 = math.cos(psi)
    s1 = math.sin(psi)
    cm[0] = 1.0
    sm[0] = 0.0
    for m in range(1, cm.size):
        cm[m] = cm[m - 1] * c1 - sm[m - 1] * s1
        sm[m] = sm[m - 1] * c1 + cm[m - 1] * s1


@njit(cache=True)
def _velocity(states, r, psi, poly, sin_shape, cos_m, sin_m):
    """Induced inflow at the points (r[i], psi[i]) (module docstring)."""
    n_shapes, n_powers = poly.shape
    n_cos = n_shapes
    top = int(cos_m.max()) if n_cos else 0
    phi = np.empty(n_shapes)
    cm = np.empty(top + 1)  # cos(m psi), sin(m psi): _harmonics
    sm = np.empty(top + 1)
    out = np.empty(r.size)
    for i in range(r.size):
        for s in range(n_shapes):
            value = 0.0
            for k in range(n_powers - 1, -1, -1):
                value = value * r[i] + poly[s, k]
            phi[s] = value
        _harmonics(psi[i], cm, sm)
        total = 0.0
        for k in range(n_cos):
            total += states[k] * phi[k] * cm[int(cos_m[k])]
        for k in range(sin_shape.size):
            total += states[n_cos + k] * phi[sin_shape[k]] * sm[int(sin_m[k])]
        out[i] = total
    return out


@njit(cache=True)
def blade_velocity(states, r, psi_b, a, out):
    """Induced inflow of every blade at its stations: out[b, i] at (r[i], psi_b[b]).

    ``a`` is the model's :class:`PetersHeArrays`; ``out`` (n_b, n_r) is filled.
    """
    poly, sin_shape, cos_m, sin_m = a.poly, a.sin_shape, a.cos_m, a.sin_m
    n_shapes, n_powers = poly.shape
    top = int(cos_m.max()) if n_shapes else 0
    phi = np.empty((r.size, n_shapes))
    for i in range(r.size):
        for s in range(n_shapes):
            value = 0.0
            for k in range(n_powers - 1, -1, -1):
                value = value * r[i] + poly[s, k]
            phi[i, s] = value
    cm = np.empty(top + 1)  # cos(m psi), sin(m psi): _harmonics
    sm = np.empty(top + 1)
    for b in range(psi_b.size):
        _harmonics(psi_b[b], cm, sm)
        for i in range(r.size):
            total = 0.0
            for k in range(n_shapes):
                total += states[k] * phi[i, k] * cm[int(cos_m[k])]
            for k in range(sin_shape.size):
                total += states[n_shapes + k] * phi[i, sin_shape[k]] * sm[int(sin_m[k])]
            out[b, i] = total


@njit(cache=True)
def mean_induced_inflow(states, a):
    """lambda_m = sqrt(3) alpha_1^0 (Peters & He 1995); ``a`` the :class:`PetersHeArrays`."""
    return math.sqrt(3.0) * states[a.mean_index]


@njit(cache=True)
def state_rates(states, lift, r, w, psi, mu, lambda_total, a, out):
    """d (alpha, beta) / d psi of the Peters-He equations (module docstring) into ``out``.

    ``lift`` (n_b, n_r) at the stations ``r`` with quadrature weights ``w``,
    blade azimuths ``psi``; ``a`` the model's :class:`PetersHeArrays`.
    """
    n_blades, n_r = lift.shape
    poly, sin_shape, cos_m, sin_m = a.poly, a.sin_shape, a.cos_m, a.sin_m
    n_shapes, n_powers = poly.shape
    span = np.zeros((n_blades, n_shapes))  # int l_q phi_s dr
    powers = np.empty(n_powers)
    for i in range(n_r):
        p = 1.0
        for k in range(n_powers):
            powers[k] = p
            p *= r[i]
        for s in range(n_shapes):
            phi = 0.0
            for k in range(n_powers):
                phi += poly[s, k] * powers[k]
            for b in range(n_blades):
                span[b, s] += lift[b, i] * w[i] * phi
    n_cos = n_shapes
    n_sin = sin_shape.size
    tau_c = np.zeros(n_cos)
    tau_s = np.zeros(n_sin)
    top = int(cos_m.max()) if n_shapes else 0
    cm = np.empty(top + 1)  # cos(m psi), sin(m psi): _harmonics
    sm = np.empty(top + 1)
    for b in range(n_blades):
        _harmonics(psi[b], cm, sm)
        for k in range(n_cos):
            tau_c[k] += span[b, k] * cm[int(cos_m[k])]
        for k in range(n_sin):
            tau_s[k] += span[b, sin_shape[k]] * sm[int(sin_m[k])]
    vt, v = mass_flow(mu, lambda_total, mean_induced_inflow(states, a))
    X = skew_parameter(mu, lambda_total)
    inv_k_cos, inv_k_sin, cos_factor, mean = a.inv_k_cos, a.inv_k_sin, a.cos_factor, a.mean_index
    y = _gauss_solve(_polyval_matrix(a.lc, X), states[:n_cos].copy())
    for k in range(n_cos):
        flow = vt if k == mean else v
        out[k] = inv_k_cos[k] * (0.5 * cos_factor[k] * tau_c[k] - flow * y[k])
    if n_sin:
        y = _gauss_solve(_polyval_matrix(a.ls, X), states[n_cos:].copy())
        for k in range(n_sin):
            out[n_cos + k] = inv_k_sin[k] * (0.5 * tau_s[k] / math.pi - v * y[k])


@dataclass(frozen=True)
class PetersHeInflow:
    """Peters-He finite-state inflow (see the module docstring).

    Attributes
    ----------
    n_blades : int
        Number of blades.
    harmonics : int
        Highest harmonic M (>= 0).
    max_degree : int or None
        Highest radial index P (>= 1); defaults to M + 1, which gives 15 states for M = 4.
    cos_states, sin_states : tuple of (n, m)
        The states of the cosine (alpha) and sine (beta) families, in order.
    arrays : PetersHeArrays
        The precomputed arrays of the compiled kernels.
    """

    n_blades: int
    harmonics: int = 4
    max_degree: int | None = None
    n_states: int = field(init=False)
    cos_states: tuple = field(init=False, repr=False)
    sin_states: tuple = field(init=False, repr=False)
    arrays: PetersHeArrays = field(init=False, repr=False)
    _uniform_tau: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        M = self.harmonics
        P = M + 1 if self.max_degree is None else self.max_degree
        if M < 0:
            raise InputError("models.inflow", "peters-he harmonics must be >= 0")
        if P < M + 1:
            raise InputError(
                "models.inflow", "peters-he max_degree must be >= harmonics + 1 (n >= m + 1)"
            )
        cos_states = [(n, m) for m in range(M + 1) for n in range(m + 1, P + 1, 2)]
        sin_states = [(n, m) for (n, m) in cos_states if m >= 1]
        # Every (n, m) pair is a cosine state: the shapes are indexed like cos_states.
        poly = np.zeros((len(cos_states), P))
        for i, (n, m) in enumerate(cos_states):
            poly[i, :n] = shape_coefficients(n, m)
        # Integral of r phi_n^0 over [0, 1]: the forcing of a uniformly loaded disk per C_T.
        moments = poly @ (1.0 / (np.arange(P) + 2.0))
        uniform_tau = np.array(
            [moments[i] if m == 0 else 0.0 for i, (_, m) in enumerate(cos_states)]
        )
        arrays = PetersHeArrays(
            poly=poly,
            sin_shape=np.array([cos_states.index(x) for x in sin_states], dtype=np.int64),
            cos_m=np.array([m for _, m in cos_states], dtype=float),
            sin_m=np.array([m for _, m in sin_states], dtype=float),
            cos_factor=np.array([1.0 / (2.0 * math.pi) if m == 0 else 1.0 / math.pi
                                 for _, m in cos_states]),
            inv_k_cos=np.array([math.pi / (2.0 * h_coefficient(n, m)) for n, m in cos_states]),
            inv_k_sin=np.array([math.pi / (2.0 * h_coefficient(n, m)) for n, m in sin_states]),
            lc=skew_coefficients(cos_states, cos_states, sine=False),
            ls=skew_coefficients(sin_states, sin_states, sine=True),
            mean_index=cos_states.index((1, 0)),
        )
        s = object.__setattr__
        s(self, "n_states", len(cos_states) + len(sin_states))
        s(self, "cos_states", tuple(cos_states))
        s(self, "sin_states", tuple(sin_states))
        s(self, "arrays", arrays)
        s(self, "_uniform_tau", uniform_tau)

    def kernel(self) -> InflowKernel:
        """The model as the compiled interface takes it (:mod:`simulator.inflow.kernel`)."""
        return InflowKernel(kind=Kind.PETERS_HE, n_states=self.n_states, peters_he=self.arrays)

    def gain_matrices(self, X: float) -> tuple[np.ndarray, np.ndarray]:
        """The skewed-wake matrices (L^c(X), L^s(X)) over ``cos_states`` and ``sin_states``."""
        return _polyval_matrix(self.arrays.lc, X), _polyval_matrix(self.arrays.ls, X)

    def shapes(self, r: np.ndarray) -> np.ndarray:
        """phi_n^m(r) for every (n, m) of ``cos_states``: shape r.shape + (n_cos,)."""
        r = np.asarray(r, dtype=float)
        poly = self.arrays.poly
        return (r[..., None] ** np.arange(poly.shape[1])) @ poly.T

    def mean_inflow(self, states: np.ndarray) -> float:
        """Mean induced inflow lambda_m = sqrt(3) alpha_1^0 (Peters & He 1995)."""
        return float(mean_induced_inflow(np.asarray(states, dtype=float), self.arrays))

    def initial_states(self, CT: float, mu: float, lambda_total: float) -> np.ndarray:
        """Steady states of a uniformly loaded disk (uniform pressure) of thrust ``CT``."""
        vt = max(math.hypot(mu, lambda_total), 1e-6)
        _, v = mass_flow(mu, lambda_total, CT / (2.0 * vt))
        vc = np.full(len(self.cos_states), v)
        vc[self.arrays.mean_index] = vt
        lc, _ = self.gain_matrices(skew_parameter(mu, lambda_total))
        alpha = lc @ (0.5 * CT * self._uniform_tau / vc)
        return np.concatenate([alpha, np.zeros(len(self.sin_states))])

    def rates(
        self,
        states: np.ndarray,
        blade_lift: np.ndarray,
        r: np.ndarray,
        psi_blades: np.ndarray,
        mu: float,
        lambda_total: float,
        dr: np.ndarray | None = None,
    ) -> np.ndarray:
        """d states / d psi; see the package docstring for the arguments."""
        w = trapezoid_weights(r) if dr is None else np.asarray(dr, dtype=float)
        out = np.empty(self.n_states)
        state_rates(np.asarray(states, dtype=float), np.ascontiguousarray(blade_lift, dtype=float),
                    np.asarray(r, dtype=float), w, np.asarray(psi_blades, dtype=float), float(mu),
                    float(lambda_total), self.arrays, out)
        return out

    def velocity(self, states: np.ndarray, r: np.ndarray, psi: np.ndarray) -> np.ndarray:
        """Induced inflow (positive down) at r/R ``r`` and azimuth ``psi`` (broadcast)."""
        r = np.asarray(r, dtype=float)
        psi = np.asarray(psi, dtype=float)
        r, psi = r + 0.0 * psi, psi + 0.0 * r  # broadcast together (cheaper than broadcast_arrays)
        a = self.arrays
        w = _velocity(np.asarray(states, dtype=float), r.ravel(), psi.ravel(), a.poly,
                      a.sin_shape, a.cos_m, a.sin_m)
        return w.reshape(r.shape)
