"""Infill search: genetic-algorithm maximization of the infill criterion.

The paper maximizes the WEIF with a genetic algorithm under the cheap
constraints and takes as many distinct local optima as there are processors.
Here pymoo's GA explores the unit cube; every design it evaluates is kept as
a candidate. A batch is then picked greedily: the best candidate that is at
least ``min_distance`` away from every evaluated, pending and already picked
design, refined by a short shrinking-radius local search, after which the
criterion is re-scored with the kriging models "believing" the pick
(Ginsbourger, Le Riche & Carraro 2010), so the next pick is the best optimum
elsewhere rather than a neighbour of the first.

The same greedy selection serves the expected hypervolume improvement of
two objectives. For the paper's Pareto EGO, NSGA-II searches the Pareto set
of the two WEIFs and the batch is spread over it.
"""

from collections.abc import Callable

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.algorithms.soo.nonconvex.ga import GA
from pymoo.core.problem import Problem
from pymoo.optimize import minimize as pymoo_minimize
from scipy.optimize import minimize as scipy_minimize

from optimizer.pareto import spread

Score = Callable[[np.ndarray], np.ndarray]
CheapG = Callable[[np.ndarray], np.ndarray] | None


class _CriterionProblem(Problem):
    """Minimize minus the criteria over the unit cube, keeping every design seen."""

    def __init__(self, scores: list[Score], dim: int, cheap_g: CheapG, n_cheap: int):
        super().__init__(n_var=dim, n_obj=len(scores), n_ieq_constr=n_cheap, xl=0.0, xu=1.0)
        self.scores = scores
        self.cheap_g = cheap_g
        self.archive: list[np.ndarray] = []

    def _evaluate(self, x, out, *args, **kwargs):
        self.archive.append(np.array(x, dtype=float))
        out["F"] = np.column_stack([-s(x) for s in self.scores])
        if self.cheap_g is not None:
            out["G"] = self.cheap_g(x)


def _initial_population(dim, population, rng, seeds):
    """Half uniform random, half Gaussian perturbations of the seed designs."""
    pop = rng.random((population, dim))
    if seeds is not None and len(seeds) > 0:
        m = population // 2
        centres = seeds[rng.integers(0, len(seeds), m)]
        pop[:m] = np.clip(centres + 0.05 * rng.standard_normal((m, dim)), 0.0, 1.0)
    return pop


def _n_cheap(cheap_g: CheapG, dim: int) -> int:
    if cheap_g is None:
        return 0
    return int(np.atleast_2d(cheap_g(np.full((1, dim), 0.5))).shape[1])


def cheap_feasible(cheap_g: CheapG, U: np.ndarray) -> np.ndarray:
    """Mask of the unit-cube designs satisfying every cheap constraint g <= 0."""
    if cheap_g is None or U.shape[0] == 0:
        return np.ones(U.shape[0], dtype=bool)
    G = np.atleast_2d(cheap_g(U))
    return np.all(G <= 0.0, axis=1)


def _visited(algorithm_cls, scores, dim, cheap_g, population, generations, rng, seeds):
    """Run a pymoo algorithm (GA or NSGA-II) on the criteria; every design it visited."""
    problem = _CriterionProblem(scores, dim, cheap_g, _n_cheap(cheap_g, dim))
    algorithm = algorithm_cls(
        pop_size=population,
        sampling=_initial_population(dim, population, rng, seeds),
        eliminate_duplicates=False,
    )
    pymoo_minimize(
        problem,
        algorithm,
        ("n_gen", generations),
        seed=int(rng.integers(2**31 - 1)),
        verbose=False,
    )
    return np.vstack(problem.archive)


def ga_candidates(
    score: Score,
    dim: int,
    rng: np.random.Generator,
    cheap_g: CheapG = None,
    seeds: np.ndarray | None = None,
    population: int = 64,
    generations: int = 40,
) -> np.ndarray:
    """Every design a GA visits while maximizing ``score`` over the unit cube.

    Parameters
    ----------
    score : callable
        Criterion to maximize, ``(m, d) -> (m,)``.
    dim : int
        Number of design variables.
    rng : numpy Generator
        Source of the initial population and of the GA's seed.
    cheap_g : callable, optional
        Cheap constraints on unit-cube designs, ``(m, d) -> (m, k)``, g <= 0 feasible.
    seeds : ndarray, optional
        Good designs to seed half of the initial population around.
    population, generations : int
        GA size.

    Returns
    -------
    ndarray, shape (population * generations, d)
    """
    return _visited(GA, [score], dim, cheap_g, population, generations, rng, seeds)


def _min_sq_distance(U: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Squared distance from each row of ``U`` to its nearest row of ``ref``."""
    if ref.shape[0] == 0:
        return np.full(U.shape[0], np.inf)
    d2 = np.sum(U**2, axis=1)[:, None] + np.sum(ref**2, axis=1)[None, :] - 2.0 * U @ ref.T
    return np.maximum(np.min(d2, axis=1), 0.0)


def _far_enough(U: np.ndarray, excluded: np.ndarray, min_distance: float) -> np.ndarray:
    return _min_sq_distance(U, excluded) >= min_distance**2


def polish(u, score, steps=40, h=1e-6):
    """L-BFGS-B ascent of ``score`` from ``u`` in the unit cube (forward differences).

    The bound-constrained quasi-Newton method lands exactly on a bound when
    the criterion increases through it, where many optima of an infill
    criterion lie (e.g. the Pareto set of the ZDT problems, x_2..x_d = 0).
    The criterion is scaled by its starting value so that the tolerances do
    not depend on its units; the ``d + 1`` points of a gradient are scored in
    one call.
    """
    d = u.size
    scale = max(abs(float(score(u[None, :])[0])), 1e-300)

    def negative(x):
        step = np.where(x + h <= 1.0, h, -h)
        values = -score(np.vstack([x, x + np.diag(step)])) / scale
        return values[0], (values[1:] - values[0]) / step

    res = scipy_minimize(
        negative, u, jac=True, method="L-BFGS-B", bounds=[(0.0, 1.0)] * d,
        options={"maxiter": steps},
    )
    return np.clip(res.x, 0.0, 1.0)


def _refine(u, value, score, rng, cheap_g, excluded, min_distance, rounds=6, samples=32):
    """Shrinking-radius random local search around ``u``, then an L-BFGS-B polish.

    The result stays feasible for the cheap constraints and distinct from
    ``excluded``; a polished design that is not is discarded.
    """
    radius = 0.05
    for _ in range(rounds):
        C = np.clip(u + radius * rng.standard_normal((samples, u.size)), 0.0, 1.0)
        C = C[cheap_feasible(cheap_g, C) & _far_enough(C, excluded, min_distance)]
        if C.shape[0]:
            s = score(C)
            j = int(np.argmax(s))
            if s[j] > value:
                u, value = C[j], s[j]
        radius *= 0.5
    if value > 0.0:
        p = polish(u, score)[None, :]
        if (
            cheap_feasible(cheap_g, p)[0]
            and _far_enough(p, excluded, min_distance)[0]
            and score(p)[0] > value
        ):
            u = p[0]
    return u


def space_filling(
    q: int, dim: int, rng: np.random.Generator, excluded: np.ndarray, cheap_g: CheapG = None
) -> np.ndarray:
    """``q`` designs picked greedily as far as possible from ``excluded`` and each other."""
    picked = np.empty((0, dim))
    for _ in range(q):
        C = rng.random((256 * dim, dim))
        ok = cheap_feasible(cheap_g, C)
        C = C[ok] if np.any(ok) else C
        d2 = _min_sq_distance(C, np.vstack([excluded, picked]))
        picked = np.vstack([picked, C[int(np.argmax(d2))]])
    return picked


def select_batch(
    candidates: np.ndarray,
    q: int,
    scorer: Callable[[np.ndarray], Score],
    excluded: np.ndarray,
    rng: np.random.Generator,
    cheap_g: CheapG = None,
    min_distance: float = 1e-3,
    monotone: bool = False,
    chunk: int = 128,
) -> np.ndarray:
    """Pick ``q`` distinct designs greedily among ``candidates``.

    Parameters
    ----------
    candidates : ndarray, shape (m, d)
        Unit-cube designs (e.g. from :func:`ga_candidates`).
    q : int
        Batch size.
    scorer : callable
        ``scorer(picked)`` returns the criterion with the models believing the
        designs ``picked`` (k, d) already observed.
    excluded : ndarray, shape (e, d)
        Evaluated and pending designs; no pick comes within ``min_distance``.
    rng, cheap_g, min_distance
        As in :func:`ga_candidates`; distance in unit-cube units.
    monotone : bool
        The criterion never rises when the models believe one more design
        (true of the expected improvement and of the expected hypervolume
        improvement without modelled constraints: the believer leaves the
        predictor unchanged, shrinks the standard errors, and both criteria
        are non-decreasing in them). Then a candidate's score before a pick
        bounds its score after, and each pick rescores only the candidates
        whose bound can still beat the best rescored one, in chunks of
        ``chunk`` ("lazy greedy", Minoux 1978): the same batch at a fraction
        of the cost.

    Returns
    -------
    ndarray, shape (q, d)
        When no candidate is left, the pick is the design farthest from all
        others (:func:`space_filling`).
    """
    dim = candidates.shape[1]
    candidates = candidates[cheap_feasible(cheap_g, candidates)]
    picked = np.empty((0, dim))
    bound = None
    for _ in range(q):
        score = scorer(picked)
        ref = np.vstack([excluded, picked])
        keep = _far_enough(candidates, ref, min_distance)
        candidates = candidates[keep]
        if candidates.shape[0] == 0:
            u = space_filling(1, dim, rng, ref, cheap_g)[0]
        else:
            if not monotone or bound is None:
                bound = score(candidates)
                j = int(np.argmax(bound))
            else:
                bound = bound[keep]
                order = np.argsort(-bound, kind="stable")
                best_j, best = -1, -np.inf
                for start in range(0, order.size, chunk):
                    idx = order[start : start + chunk]
                    bound[idx] = score(candidates[idx])
                    k = int(np.argmax(bound[idx]))
                    if bound[idx[k]] > best:
                        best_j, best = int(idx[k]), float(bound[idx[k]])
                    if start + chunk >= order.size or best >= bound[order[start + chunk]]:
                        break
                j = best_j
            u = _refine(candidates[j], bound[j], score, rng, cheap_g, ref, min_distance)
        picked = np.vstack([picked, u])
    return picked


def nsga2_pareto_set(
    scores: list[Score],
    dim: int,
    rng: np.random.Generator,
    cheap_g: CheapG = None,
    seeds: np.ndarray | None = None,
    population: int = 64,
    generations: int = 40,
) -> tuple[np.ndarray, np.ndarray]:
    """Designs visited by NSGA-II (Deb et al. 2002) maximizing several criteria.

    Every design of every generation is returned, not only the final
    population, so that the Pareto set of the criteria can be taken over the
    whole search.

    Returns
    -------
    U : ndarray, shape (population * generations, d)
        Designs (unit cube).
    F : ndarray, shape (population * generations, n_criteria)
        Their criterion values (to maximize).
    """
    U = _visited(NSGA2, scores, dim, cheap_g, population, generations, rng, seeds)
    F = np.column_stack([s(U) for s in scores])
    return U, F


def select_spread(
    U: np.ndarray,
    F: np.ndarray,
    q: int,
    excluded: np.ndarray,
    rng: np.random.Generator,
    cheap_g: CheapG = None,
    min_distance: float = 1e-3,
) -> np.ndarray:
    """``q`` designs of a Pareto set spread over its criterion values, all distinct.

    Designs too close to ``excluded`` are dropped first; if fewer than ``q``
    remain, the batch is completed by space filling.
    """
    dim = excluded.shape[1] if excluded.size else U.shape[1]
    keep = _far_enough(U, excluded, min_distance) & cheap_feasible(cheap_g, U)
    U, F = U[keep], F[keep]
    picked = np.empty((0, dim))
    for i in spread(F, q) if U.shape[0] else []:
        if _far_enough(U[i : i + 1], picked, min_distance)[0]:
            picked = np.vstack([picked, U[i]])
    if picked.shape[0] < q:
        more = space_filling(q - picked.shape[0], dim, rng, np.vstack([excluded, picked]), cheap_g)
        picked = np.vstack([picked, more])
    return picked
