"""Kriging surrogate: ordinary kriging (constant trend) on the unit cube.

The model of EGO (Jones, Schonlau & Welch 1998, section 2, Eqs. 4-9): a
constant mean plus a stationary Gaussian process with an anisotropic
correlation, one length scale per design variable, fitted by maximizing the
concentrated log-likelihood (mean and process variance in closed form, the
length scales by L-BFGS-B). The correlation is Matern 5/2 (twice
differentiable and better conditioned than the Gaussian at small length
scales); a small nugget on the diagonal keeps near-duplicate designs from
making it singular. Outputs are standardized before fitting.

Why not scikit-learn's GaussianProcessRegressor (measured): its likelihood
gradient builds an (n, n, d) tensor per evaluation, 0.09 s at n = 500,
d = 16 on this machine and about 2 s for a warm-started fit, seconds more
when the cores are shared. Here the gradient is
``1/2 tr((a a^T / sigma^2 - R^-1) dR/dlog(l_k))`` with
``dR/dlog(l_k) = g(r) * (x_ik - x_jk)^2 / l_k^2`` for Matern 5/2, and the sum
over i, j for all k is two matrix products, so one evaluation costs one
Cholesky factorization, one inverse and an n x n x d product.

Hyperparameters can be warm-started from a previous fit, which keeps refits
cheap as data grow.
"""

import numpy as np
from scipy.linalg import cho_solve, cholesky, solve_triangular
from scipy.optimize import minimize

#: Bounds of the correlation length scales in unit-cube units.
LENGTH_SCALE_BOUNDS = (1e-2, 1e2)
#: Default starting length scale.
LENGTH_SCALE_START = 0.5
SQRT5 = np.sqrt(5.0)


def scaled_distance(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Euclidean distances between the rows of A and of B (already divided by the length scales)."""
    d2 = np.sum(A**2, axis=1)[:, None] + np.sum(B**2, axis=1)[None, :] - 2.0 * A @ B.T
    return np.sqrt(np.maximum(d2, 0.0))


def matern52(r: np.ndarray) -> np.ndarray:
    """Matern 5/2 correlation of the scaled distance r."""
    return (1.0 + SQRT5 * r + 5.0 / 3.0 * r**2) * np.exp(-SQRT5 * r)


class Kriging:
    """Ordinary kriging model of one scalar response.

    Parameters
    ----------
    nugget : float
        Added to the correlation matrix diagonal (relative to the process
        variance).
    """

    def __init__(self, nugget: float = 1e-6):
        self.nugget = nugget

    # ------------------------------------------------------------ internals

    def _factor(self, U: np.ndarray, log_l: np.ndarray):
        """Cholesky factor of the correlation matrix, or None if not positive definite."""
        Xs = U / np.exp(log_l)
        r = scaled_distance(Xs, Xs)
        R = matern52(r)
        R[np.diag_indices_from(R)] += self.nugget
        try:
            return cholesky(R, lower=True, check_finite=False), Xs, r
        except np.linalg.LinAlgError:
            return None, Xs, r

    def _neg_log_likelihood(self, log_l: np.ndarray, U: np.ndarray, z: np.ndarray):
        """Minus the concentrated log-likelihood and its gradient in log length scale."""
        L, Xs, r = self._factor(U, log_l)
        if L is None:
            return 1e10, np.zeros_like(log_l)
        n = z.size
        ones = np.ones(n)
        rho = cho_solve((L, True), ones, check_finite=False)
        mu = rho @ z / (rho @ ones)
        e = z - mu
        alpha = cho_solve((L, True), e, check_finite=False)
        sigma2 = max(e @ alpha / n, 1e-300)
        log_lik = -0.5 * n * np.log(sigma2) - np.sum(np.log(np.diag(L)))
        Rinv = cho_solve((L, True), np.eye(n), check_finite=False)
        g = 5.0 / 3.0 * (1.0 + SQRT5 * r) * np.exp(-SQRT5 * r)
        M = (np.outer(alpha, alpha) / sigma2 - Rinv) * g
        m = M.sum(axis=1)
        grad = m @ Xs**2 - np.sum(Xs * (M @ Xs), axis=0)
        return -log_lik, -grad

    def _condition(self, U, z, log_l, mu=None, sigma2=None):
        """Set the kriging predictor for data (U, z) at fixed length scales."""
        L, _, _ = self._factor(U, log_l)
        if L is None:
            raise np.linalg.LinAlgError("correlation matrix is not positive definite")
        n = z.size
        rho = cho_solve((L, True), np.ones(n), check_finite=False)
        if mu is None:
            mu = float(rho @ z / rho.sum())
        alpha = cho_solve((L, True), z - mu, check_finite=False)
        if sigma2 is None:
            sigma2 = float(max((z - mu) @ alpha / n, 1e-300))
        self.U_, self.z_, self.theta_ = U, z, np.asarray(log_l, dtype=float)
        self.L_, self.rho_, self.alpha_ = L, rho, alpha
        self.mu_, self.sigma2_ = mu, sigma2

    # ---------------------------------------------------------------- public

    def fit(
        self,
        U: np.ndarray,
        y: np.ndarray,
        theta0: np.ndarray | None = None,
        restarts: int = 0,
        seed: int = 0,
        optimize: bool = True,
    ) -> "Kriging":
        """Fit the length scales by maximum likelihood and condition on the data.

        Parameters
        ----------
        U : ndarray, shape (n, d)
            Designs in the unit cube.
        y : ndarray, shape (n,)
            Finite responses.
        theta0 : ndarray, shape (d,), optional
            Log length scales to start from (a previous fit's ``theta_``);
            default log 0.5 for every variable.
        restarts : int
            Additional maximizations from log-uniform random length scales.
        seed : int
            Seed of those starting points.
        optimize : bool
            If False, keep ``theta0`` and only condition on the data.

        Returns
        -------
        self
        """
        U = np.asarray(U, dtype=float)
        y = np.asarray(y, dtype=float).reshape(-1)
        d = U.shape[1]
        self.y_mean_ = float(np.mean(y))
        scale = float(np.std(y))
        self.y_std_ = scale if scale > 0.0 else 1.0
        z = (y - self.y_mean_) / self.y_std_
        start = np.full(d, np.log(LENGTH_SCALE_START)) if theta0 is None else np.asarray(theta0)
        best = start
        if optimize:
            bounds = [tuple(np.log(LENGTH_SCALE_BOUNDS))] * d
            rng = np.random.default_rng(seed)
            starts = [start] + [rng.uniform(np.log(0.05), np.log(2.0), d) for _ in range(restarts)]
            best_value = np.inf
            for x0 in starts:
                res = minimize(
                    self._neg_log_likelihood,
                    x0,
                    args=(U, z),
                    jac=True,
                    method="L-BFGS-B",
                    bounds=bounds,
                    options={"maxiter": 200},
                )
                if res.fun < best_value:
                    best, best_value = res.x, res.fun
            self.log_likelihood_ = -float(best_value)
        self._condition(U, z, best)
        return self

    def predict(self, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Kriging predictor and its standard error (Jones et al. Eqs. 7, 9).

        Parameters
        ----------
        U : ndarray, shape (m, d)
            Designs in the unit cube.

        Returns
        -------
        mean, std : ndarray, shape (m,)
            In the response's units.
        """
        Xs = np.asarray(U, dtype=float) / np.exp(self.theta_)
        r = matern52(scaled_distance(Xs, self.U_ / np.exp(self.theta_)))
        mean = self.mu_ + r @ self.alpha_
        v = solve_triangular(self.L_, r.T, lower=True, check_finite=False)
        trend = (1.0 - r @ self.rho_) ** 2 / self.rho_.sum()
        s2 = self.sigma2_ * np.maximum(1.0 + self.nugget - np.sum(v**2, axis=0) + trend, 0.0)
        return self.y_mean_ + self.y_std_ * mean, self.y_std_ * np.sqrt(s2)

    def loo(self) -> tuple[np.ndarray, np.ndarray]:
        """Leave-one-out predictions at the fitted designs, length scales kept.

        In closed form (Dubrule 1983): with the constant mean re-estimated
        without point i, the prediction error is ``a_i / Q_ii`` and its variance
        ``sigma^2 / Q_ii``, where ``Q = R^-1 - R^-1 1 1^T R^-1 / (1^T R^-1 1)``
        and ``a = Q z = R^-1 (z - mu)``.

        Returns
        -------
        mean, std : ndarray, shape (n,)
            In the response's units.
        """
        n = self.z_.size
        Rinv_diag = np.sum(solve_triangular(self.L_, np.eye(n), lower=True) ** 2, axis=0)
        q = np.maximum(Rinv_diag - self.rho_**2 / self.rho_.sum(), 1e-300)
        mean = self.z_ - self.alpha_ / q
        std = np.sqrt(self.sigma2_ / q)
        return self.y_mean_ + self.y_std_ * mean, self.y_std_ * std

    def believe(self, U_new: np.ndarray) -> "Kriging":
        """The model with ``U_new`` added as if observed at their predicted means.

        The "kriging believer" of Ginsbourger, Le Riche & Carraro (2010): the
        predictor is unchanged but the standard error collapses at (and near)
        the new points, so an infill criterion no longer favours them. The
        length scales, mean, process variance and output scaling are kept.
        """
        U_new = np.asarray(U_new, dtype=float).reshape(-1, self.U_.shape[1])
        if U_new.shape[0] == 0:
            return self
        y_new, _ = self.predict(U_new)
        out = Kriging(self.nugget)
        out.y_mean_, out.y_std_ = self.y_mean_, self.y_std_
        z_new = (y_new - self.y_mean_) / self.y_std_
        out._condition(
            np.vstack([self.U_, U_new]),
            np.concatenate([self.z_, z_new]),
            self.theta_,
            mu=self.mu_,
            sigma2=self.sigma2_,
        )
        return out
