"""Infill criteria: expected improvement, weighted expected improvement, feasibility.

All functions are vectorized over designs and take the kriging predictor
``y`` and its standard error ``s`` (same units as the response).
"""

import numpy as np
from scipy.special import ndtr

_SQRT_2PI = np.sqrt(2.0 * np.pi)


def _normal_pdf(u):
    """Standard normal density (the expression of scipy.stats.norm.pdf, without its
    argument checking, which cost most of an infill search's time)."""
    return np.exp(-(u**2) / 2.0) / _SQRT_2PI


def _improvement_terms(y, s, f_min):
    y = np.asarray(y, dtype=float)
    s = np.asarray(s, dtype=float)
    positive = s > 0.0
    s_safe = np.where(positive, s, 1.0)
    u = (f_min - y) / s_safe
    chi1 = (f_min - y) * ndtr(u)
    chi2 = s_safe * _normal_pdf(u)
    return positive, chi1, chi2


def expected_improvement(y, s, f_min: float) -> np.ndarray:
    """Expected improvement over ``f_min`` for minimization.

    ``E[I] = (f_min - y) Phi(u) + s phi(u)``, ``u = (f_min - y) / s``, and 0
    where ``s = 0`` (Jones, Schonlau & Welch 1998, Eq. 15).
    """
    positive, chi1, chi2 = _improvement_terms(y, s, f_min)
    return np.where(positive, chi1 + chi2, 0.0)


def weighted_expected_improvement(y, s, f_min: float, w: float) -> np.ndarray:
    """Weighted expected improvement function (WEIF) of the paper, Eq. (11).

    ``WEIF = w (f_min - y) Phi(u) + (1 - w) s phi(u)`` where ``s > 0``, else 0
    (Sobester, Leary & Keane 2005). ``w = 0.5`` is half the expected
    improvement; ``w = 1`` keeps only the exploitation term (improvement of the
    predictor), ``w = 0`` only the exploration term (the standard error).

    Parameters
    ----------
    y, s : array_like
        Kriging predictor and standard error.
    f_min : float
        Best feasible observed response.
    w : float
        Weight in [0, 1].
    """
    if not 0.0 <= w <= 1.0:
        raise ValueError("the WEIF weight w must lie in [0, 1]")
    positive, chi1, chi2 = _improvement_terms(y, s, f_min)
    return np.where(positive, w * chi1 + (1.0 - w) * chi2, 0.0)


def probability_of_feasibility(g, s) -> np.ndarray:
    """Probability that every kriging-modelled constraint satisfies g <= 0.

    ``PF = prod_k Phi(-g_k / s_k)`` with independent constraint models
    (Schonlau, Welch & Jones 1998); a constraint with ``s = 0`` counts as
    feasible exactly when its predictor is <= 0.

    Parameters
    ----------
    g, s : array_like, shape (n, k)
        Constraint predictors and standard errors.

    Returns
    -------
    ndarray, shape (n,)
    """
    g = np.atleast_2d(np.asarray(g, dtype=float))
    s = np.atleast_2d(np.asarray(s, dtype=float))
    positive = s > 0.0
    p = np.where(positive, ndtr(-g / np.where(positive, s, 1.0)), (g <= 0.0).astype(float))
    return np.prod(p, axis=1)


def _partial_expectation(c, y, s) -> np.ndarray:
    """``E[max(c - Y, 0)]`` for ``Y ~ N(y, s^2)``, broadcast; ``max(c - y, 0)`` where s = 0."""
    positive = s > 0.0
    s_safe = np.where(positive, s, 1.0)
    with np.errstate(invalid="ignore"):
        u = (c - y) / s_safe
        value = (c - y) * ndtr(u) + s_safe * _normal_pdf(u)
    value = np.where(np.isneginf(c), 0.0, np.where(np.isposinf(c), np.inf, value))
    return np.where(positive, value, np.maximum(c - y, 0.0))


def expected_hypervolume_improvement(mean, std, front, reference) -> np.ndarray:
    """Expected gain in two-objective hypervolume of a design with Gaussian objectives.

    The criterion of Emmerich, Giannakoglou & Naujoks (2006), computed exactly
    in two dimensions (minimization, independent objectives). With the front
    sorted by the first objective, ``a_1 < ... < a_m`` and ``b_1 > ... > b_m``,
    the region the front leaves free below the reference ``r`` is the union of
    the strips ``a_i <= z1 < a_{i+1}``, ``z2 < b_i`` (``a_0 = -inf``,
    ``a_{m+1} = r1``, ``b_0 = r2``). A design with objectives ``Y`` gains
    ``sum_i (a_{i+1} - max(a_i, Y1))^+ (b_i - Y2)^+`` and, with ``Y1`` and ``Y2``
    independent, in expectation

        ``EHVI = sum_i [psi_1(a_{i+1}) - psi_1(a_i)] psi_2(b_i)``,
        ``psi_j(c) = E[(c - Y_j)^+] = (c - y_j) Phi(u) + s_j phi(u)``, ``u = (c - y_j) / s_j``,

    each factor the expected improvement of Jones, Schonlau & Welch (1998)
    over a bound (the same strip decomposition as Emmerich, Deutz & Klinkenberg
    2011). With ``s = 0`` it is the exact hypervolume improvement of the
    predictor.

    Parameters
    ----------
    mean, std : array_like, shape (n, 2)
        Predicted objectives and their standard errors.
    front : array_like, shape (p, 2)
        Objectives of the current designs (dominated ones and points beyond
        the reference are ignored).
    reference : array_like, shape (2,)
        Hypervolume reference point.

    Returns
    -------
    ndarray, shape (n,)
    """
    mean = np.atleast_2d(np.asarray(mean, dtype=float))
    std = np.atleast_2d(np.asarray(std, dtype=float))
    r = np.asarray(reference, dtype=float)
    F = np.asarray(front, dtype=float).reshape(-1, 2)
    F = F[np.all(np.isfinite(F), axis=1) & np.all(F < r, axis=1)]
    order = np.lexsort((F[:, 1], F[:, 0]))
    F = F[order]
    if len(F):
        F = F[np.concatenate([[True], F[1:, 1] < np.minimum.accumulate(F[:, 1])[:-1]])]
    a = np.concatenate([[-np.inf], F[:, 0], [r[0]]])
    b = np.concatenate([[r[1]], F[:, 1]])
    psi1 = _partial_expectation(a[None, :], mean[:, :1], std[:, :1])
    psi2 = _partial_expectation(b[None, :], mean[:, 1:], std[:, 1:])
    return np.maximum(np.sum((psi1[:, 1:] - psi1[:, :-1]) * psi2, axis=1), 0.0)
