"""Efficient Global Optimization with an ask/tell interface (paper, section III.B).

EGO (Jones, Schonlau & Welch 1998) fits kriging surrogates to the evaluated
designs and picks the next designs by maximizing an infill criterion: with
one objective the weighted expected improvement (WEIF, paper Eq. 11) times
the probability that the kriging-modelled constraints are satisfied; with two
objectives by default the expected hypervolume improvement (EHVI), or the
paper's Pareto set of the two WEIFs (``infill="pareto-weif"``). Cheap
constraints are evaluated exactly throughout the infill search.

State and reproducibility
-------------------------
Everything ``ask`` returns is a pure function of the seed, the constructor
arguments, the told data *in the order told* and the pending designs passed
to it: each ask draws its random numbers from a generator seeded with
``(seed, number of told points, number of pending points)``, and the kriging
hyperparameters are warm-started along a fixed chain of checkpoints
(n = 4, 5, 6, 8, 10, ... growing by 25 %) over prefixes of the told data, so a
process that tells the same evaluations in the same order (in one call or
many) asks the same designs. A restarted service therefore resumes exactly if
it rebuilds the EGO with the same arguments and tells the stored evaluations
in their original order. Linear algebra runs on one BLAS thread (results
agree across machines where numpy's do).

Iterations, weight schedule and stopping (paper, section IV)
------------------------------------------------------------
The told points after the first ``n_initial`` are grouped into iterations of
``batch_size`` in the order told. w = 0.2 (global search) until an iteration
fails to improve the best feasible objective, then w = 0.8 (local search).
With two objectives, an iteration improves when it adds a design to the
non-dominated set. Stopping rules (``stopping``):

- ``"learned"`` (default): the surrogates have learned when the largest
  expected improvement at the start of an iteration (with two objectives the
  expected hypervolume improvement), found by the infill search itself, is
  below ``stop_tolerance`` of the objective's observed range (of the area
  between the front's ideal point and the hypervolume reference) at the start
  of ``stop_patience`` consecutive iterations;
- ``"paper"``: an iteration at w = 0.8 failed to improve;
- ``"budget"``: never (the caller stops at its budget).

Basin restart (one objective, ``basin_restart=True``): once the best value has
stagnated for 2 d iterations, its basin (hill-valley clustering of the told
designs) is set aside and the search goes on in the next-best basin; see
``EGO._set_aside``.
"""

import hashlib
from collections import OrderedDict
from collections.abc import Callable

import numpy as np
from threadpoolctl import threadpool_limits

from optimizer.acquisition import (
    expected_hypervolume_improvement,
    expected_improvement,
    probability_of_feasibility,
    weighted_expected_improvement,
)
from optimizer.infill import (
    ga_candidates,
    nsga2_pareto_set,
    polish,
    select_batch,
    select_spread,
    space_filling,
)
from optimizer.kriging import Kriging, scaled_distance
from optimizer.pareto import non_dominated
from optimizer.space import DesignSpace
from optimizer.trust import SurrogateTrust, model_trust

#: First checkpoint of the hyperparameter warm-start chain and its growth ratio.
FIRST_CHECKPOINT, CHECKPOINT_GROWTH = 4, 1.25
#: Random restarts of the likelihood maximization at checkpoints up to this size;
#: beyond it a fit costs O(n^3) per iteration and the warm start is kept alone.
RESTART_LIMIT, N_RESTARTS = 150, 2
#: Infill criteria of Pareto EGO.
INFILL = ("ehvi", "pareto-weif")
#: Stopping rules.
STOPPING = ("learned", "paper", "budget")
#: Basin restart (one objective): a region has stagnated when its best value
#: improved by less than ``stop_tolerance`` of its magnitude over this many
#: iterations per design variable; basins by hill-valley clustering, with
#: this many interior points per test and candidate links per design.
STAGNATION_ITERATIONS, HILL_VALLEY_POINTS, HILL_VALLEY_LINKS = 2, 5, 3
#: Hypervolume reference of the infill: the front's nadir plus this share of its range.
REFERENCE_MARGIN = 0.1


class _Memo(OrderedDict):
    """A bounded process-wide memo (least recently used entries dropped)."""

    def __init__(self, size: int):
        super().__init__()
        self.size = size

    def get_fresh(self, key):
        if key in self:
            self.move_to_end(key)
            return self[key]
        return None

    def put(self, key, value) -> None:
        self[key] = value
        if len(self) > self.size:
            self.popitem(last=False)


#: Process-wide memo of checkpoint hyperparameters, keyed by a digest of the data
#: prefix and settings. The values are a pure function of the key, so an EGO
#: rebuilt from the same evaluations (as the service does for every batch) reuses
#: them instead of refitting the chain.
_CHECKPOINT_THETA = _Memo(4096)
#: Process-wide memo of what an ask without pending designs returned at a given
#: state: the designs (per batch size) and the largest expected improvement that
#: the learned stopping rule reads. Also a pure function of the key.
_ASKED = _Memo(1024)


def _checkpoints(n: int) -> list[int]:
    out, c = [], FIRST_CHECKPOINT
    while c <= n:
        out.append(c)
        c = max(c + 1, int(round(c * CHECKPOINT_GROWTH)))
    return out


def _derived_seed(*keys: int) -> int:
    return int(np.random.SeedSequence([int(k) for k in keys]).generate_state(1)[0])


def _name(f) -> str:
    return "" if f is None else getattr(f, "__qualname__", repr(f))


class EGO:
    """Efficient Global Optimization, one batch at a time.

    Parameters
    ----------
    space : DesignSpace
        Design variables and bounds.
    n_objectives : int
        1, or 2 (weighted sum when ``objective_weight`` is given, else Pareto EGO).
    n_constraints : int
        Number of expensive constraints told in ``G`` (g <= 0 feasible), each
        modelled by kriging.
    batch_size : int
        Designs per ``ask`` by default, and the size of an iteration of the
        weight schedule and of the stopping rules.
    seed : int
        Seed of the initial design and of every ask.
    cheap_constraints : callable, optional
        ``g = cheap_constraints(X)`` on physical designs (n, d) returning
        (n, k), g <= 0 feasible: vectorized and exact, evaluated on every
        design the infill search considers and on every told design, never
        modelled. Its columns are not part of ``G``.
    n_initial : int, optional
        Size of the initial design (default 10 d, the rule of Jones et al.);
        iterations are counted after these points.
    objective_weight : float, optional
        With two objectives, W in ``W f1 + (1 - W) f2`` (paper's weighted-sum
        approach); one kriging model of the weighted sum is used.
    infill : str
        Pareto EGO's criterion: ``"ehvi"`` (default; expected hypervolume
        improvement, batch by the kriging believer) or ``"pareto-weif"`` (the
        paper: NSGA-II on the two WEIFs, a batch spread over their Pareto set).
    stopping : str
        ``"learned"`` (default), ``"paper"`` or ``"budget"``; see the module
        docstring.
    stop_tolerance : float
        Learned rule: largest expected improvement as a share of the
        objective's range (of the front's box with two objectives).
    stop_patience : int
        Learned rule: consecutive iterations below the tolerance.
    weights : tuple of float
        WEIF weights of the global and of the local phase (paper: 0.2, 0.8).
    population, generations : int
        Size of the genetic algorithm maximizing the criterion.
    min_distance : float
        Smallest distance, in unit-cube units, between a proposed design and any
        evaluated, pending or other proposed design.
    nugget : float
        Kriging nugget in standardized output units.
    basin_restart : bool
        One objective: set aside a basin whose best value stagnated and search
        the next-best one (default True); see :meth:`_set_aside`.
    objective_transform : callable, optional
        Monotone increasing map applied to the (weighted) objective before it
        is modelled, e.g. ``np.log`` for a positive objective spanning decades
        (Jones, Schonlau & Welch 1998 model log f for Goldstein-Price). The
        expected improvement is then measured on the transformed scale;
        ``best`` and the paper's stopping rule use the objective itself.
    """

    def __init__(
        self,
        space: DesignSpace,
        n_objectives: int = 1,
        n_constraints: int = 0,
        batch_size: int = 4,
        seed: int = 0,
        *,
        cheap_constraints: Callable[[np.ndarray], np.ndarray] | None = None,
        n_initial: int | None = None,
        objective_weight: float | None = None,
        infill: str = "ehvi",
        stopping: str = "learned",
        stop_tolerance: float = 1e-3,
        stop_patience: int = 2,
        weights: tuple[float, float] = (0.2, 0.8),
        population: int = 64,
        generations: int = 40,
        min_distance: float = 1e-3,
        nugget: float = 1e-6,
        objective_transform: Callable[[np.ndarray], np.ndarray] | None = None,
        basin_restart: bool = True,
    ):
        if n_objectives not in (1, 2):
            raise ValueError("n_objectives must be 1 or 2")
        if objective_weight is not None and (n_objectives != 2 or not 0 <= objective_weight <= 1):
            raise ValueError("objective_weight W in [0, 1] applies to two objectives")
        if n_constraints < 0 or batch_size < 1:
            raise ValueError("n_constraints must be >= 0 and batch_size >= 1")
        if infill not in INFILL:
            raise ValueError(f"infill must be one of {', '.join(INFILL)}")
        if stopping not in STOPPING:
            raise ValueError(f"stopping must be one of {', '.join(STOPPING)}")
        if not stop_tolerance > 0 or stop_patience < 1:
            raise ValueError("stop_tolerance must be > 0 and stop_patience >= 1")
        self.space = space
        self.n_objectives = n_objectives
        self.n_constraints = n_constraints
        self.batch_size = batch_size
        self.seed = int(seed)
        self.cheap_constraints = cheap_constraints
        self.n_initial = 10 * space.dim if n_initial is None else int(n_initial)
        self.objective_weight = objective_weight
        self.infill = infill
        self.stopping = stopping
        self.stop_tolerance = float(stop_tolerance)
        self.stop_patience = int(stop_patience)
        self.weights = weights
        self.population = population
        self.generations = generations
        self.min_distance = min_distance
        self.nugget = nugget
        self.objective_transform = objective_transform
        self.basin_restart = bool(basin_restart)
        d = space.dim
        self._X = np.empty((0, d))
        self._U = np.empty((0, d))
        self._Y = np.empty((0, n_objectives))
        self._G = np.empty((0, n_constraints))
        self._cheap = np.empty((0, 0))
        self._models_cache: tuple[int, list, list] | None = None

    # ------------------------------------------------------------------ data

    @property
    def X(self) -> np.ndarray:
        """Told designs, physical units, shape (n, d)."""
        return self._X.copy()

    @property
    def Y(self) -> np.ndarray:
        """Told objectives, shape (n, n_objectives); NaN marks a failed evaluation."""
        return self._Y.copy()

    @property
    def G(self) -> np.ndarray:
        """Told expensive constraints, shape (n, n_constraints)."""
        return self._G.copy()

    @property
    def pareto_mode(self) -> bool:
        """True for two objectives without a weighted-sum scalarization."""
        return self.n_objectives == 2 and self.objective_weight is None

    @property
    def feasible(self) -> np.ndarray:
        """Mask of told designs that succeeded and satisfy every constraint."""
        ok = np.all(np.isfinite(self._Y), axis=1)
        if self.n_constraints:
            ok &= np.all(np.isfinite(self._G), axis=1) & np.all(
                np.nan_to_num(self._G, nan=1.0) <= 0.0, axis=1
            )
        if self._cheap.size:
            ok &= np.all(self._cheap <= 0.0, axis=1)
        return ok

    def initial_design(self, n: int | None = None) -> np.ndarray:
        """Latin-hypercube initial design in physical units, shape (n, d).

        ``n`` defaults to ``n_initial`` and, if given, replaces it. The design
        depends on the seed only, so calling this again after a restart
        returns the same points.
        """
        if n is not None:
            self.n_initial = int(n)
        return self.space.latin_hypercube(self.n_initial, seed=_derived_seed(self.seed, 0))

    def tell(self, X, Y, G=None) -> None:
        """Add evaluated designs.

        Parameters
        ----------
        X : array_like, shape (n, d)
            Designs in physical units.
        Y : array_like, shape (n, n_objectives) or (n,) for one objective
            Objectives to minimize; NaN (or inf) marks a failed evaluation,
            counted infeasible and not modelled.
        G : array_like, shape (n, n_constraints), optional
            Expensive constraints, g <= 0 feasible; required when
            ``n_constraints > 0``; NaN for a failed evaluation.
        """
        X = self.space.check(X)
        n = X.shape[0]
        Y = np.asarray(Y, dtype=float).reshape(n, -1)
        if Y.shape[1] != self.n_objectives:
            raise ValueError(f"Y must have shape ({n}, {self.n_objectives})")
        Y = np.where(np.isfinite(Y), Y, np.nan)
        if self.n_constraints:
            if G is None:
                raise ValueError("G is required when n_constraints > 0")
            G = np.asarray(G, dtype=float).reshape(n, -1)
            if G.shape[1] != self.n_constraints:
                raise ValueError(f"G must have shape ({n}, {self.n_constraints})")
            G = np.where(np.isfinite(G), G, np.nan)
        else:
            G = np.empty((n, 0))
        self._X = np.vstack([self._X, X])
        self._U = np.vstack([self._U, self.space.to_unit(X)])
        self._Y = np.vstack([self._Y, Y])
        self._G = np.vstack([self._G, G])
        if self.cheap_constraints is not None:
            cheap = np.atleast_2d(np.asarray(self.cheap_constraints(X), dtype=float)).reshape(n, -1)
            self._cheap = cheap if self._cheap.size == 0 else np.vstack([self._cheap, cheap])
        self._models_cache = None

    def _prefix(self, n: int) -> "EGO":
        """This optimizer as it was when the first ``n`` designs had been told."""
        other = object.__new__(EGO)
        other.__dict__.update(self.__dict__)
        other._X, other._U = self._X[:n], self._U[:n]
        other._Y, other._G = self._Y[:n], self._G[:n]
        other._cheap = self._cheap[:n] if self._cheap.size else self._cheap
        other._models_cache = None
        return other

    # ------------------------------------------------------------- schedule

    def _targets(self) -> list[tuple[str, np.ndarray]]:
        """Modelled objective columns: name and values for every told design."""
        if self.n_objectives == 1:
            return [("f", self._Y[:, 0])]
        if self.objective_weight is not None:
            W = self.objective_weight
            return [("f", W * self._Y[:, 0] + (1.0 - W) * self._Y[:, 1])]
        return [("f0", self._Y[:, 0]), ("f1", self._Y[:, 1])]

    def _improved(self, start: int, end: int) -> bool:
        feasible = self.feasible
        if self.pareto_mode:
            idx = np.flatnonzero(feasible[:end])
            if idx.size == 0:
                return False
            front = non_dominated(self._Y[idx])
            new = idx >= start
            old_front = self._Y[idx[front & ~new]]
            for y in self._Y[idx[front & new]]:
                if not np.any(np.all(old_front == y, axis=1)):
                    return True
            return False
        f = self._targets()[0][1]
        before = f[:start][feasible[:start]]
        after = f[:end][feasible[:end]]
        if after.size == 0:
            return False
        return before.size == 0 or after.min() < before.min()

    def _schedule(self) -> tuple[int, bool]:
        """Phase (0 global, 1 local) and the paper's rule from the completed iterations."""
        phase, converged = 0, False
        start = self.n_initial
        while start + self.batch_size <= self._X.shape[0]:
            if not self._improved(start, start + self.batch_size):
                if phase == 0:
                    phase = 1
                else:
                    converged = True
            start += self.batch_size
        return phase, converged

    @property
    def w(self) -> float:
        """WEIF weight of the next ask (0.2 global, then 0.8 local)."""
        return self.weights[self._schedule()[0]]

    def _iteration_starts(self) -> list[int]:
        """Numbers of told designs at which the iterations so far started."""
        n = self._X.shape[0]
        if n < self.n_initial:
            return []
        return list(range(self.n_initial, n + 1, self.batch_size))

    def learning_curve(self) -> list[tuple[int, float]]:
        """Largest expected improvement at the start of every iteration so far.

        As a share of the objective's range (of the front's box with two
        objectives), the quantity the learned stopping rule compares with
        ``stop_tolerance``; ``(told designs, share)`` pairs. An iteration whose
        start this process has not asked at is asked again (the ask is a pure
        function of the data, so the value is the one it had).
        """
        with threadpool_limits(limits=1, user_api="blas"):
            return [(c, self._improvement_at(c)) for c in self._iteration_starts()]

    def _improvement_at(self, c: int) -> float:
        key = self._state_key(c)
        memo = _ASKED.get_fresh(key)
        if memo is None:
            (self if c == self._X.shape[0] else self._prefix(c))._ask(self.batch_size, None)
            memo = _ASKED.get_fresh(key)
        return memo["improvement"]

    @property
    def stop_reason(self) -> str | None:
        """Why the stopping rule says to stop, or None while it does not."""
        if self.stopping == "paper":
            if self._schedule()[1]:
                return (
                    f"paper's rule: an iteration of {self.batch_size} designs at "
                    f"w = {self.weights[1]:g} did not improve"
                )
            return None
        if self.stopping == "budget":
            return None
        starts = self._iteration_starts()[-self.stop_patience :]
        if len(starts) < self.stop_patience:
            return None
        with threadpool_limits(limits=1, user_api="blas"):
            values = [self._improvement_at(c) for c in starts]
        if max(values) >= self.stop_tolerance:
            return None
        what = (
            "expected hypervolume improvement (share of the front's box)"
            if self.pareto_mode
            else "expected improvement (share of the objective's range)"
        )
        return (
            f"learned: the largest {what} stayed below {self.stop_tolerance:g} for "
            f"{self.stop_patience} iterations of {self.batch_size} designs "
            f"(last {max(values):.2g})"
        )

    @property
    def converged(self) -> bool:
        """Whether the stopping rule (``stopping``) says to stop."""
        return self.stop_reason is not None

    # --------------------------------------------------------------- models

    def _modelled(self, values: np.ndarray) -> np.ndarray:
        """Objective values on the modelled scale (``objective_transform``), NaN if invalid."""
        if self.objective_transform is None:
            return values
        with np.errstate(all="ignore"):
            out = np.asarray(self.objective_transform(values), dtype=float)
        return np.where(np.isfinite(out), out, np.nan)

    def _settings(self) -> tuple:
        return (
            self.seed, self.n_initial, self.batch_size, self.objective_weight, self.infill,
            self.weights, self.population, self.generations, self.min_distance, self.nugget,
            _name(self.objective_transform), _name(self.cheap_constraints),
            self.basin_restart, self.stop_tolerance,
        )

    def _state_key(self, c: int) -> bytes:
        """Digest of the first ``c`` told designs and of every setting an ask depends on."""
        h = hashlib.blake2b(digest_size=20)
        h.update(repr(("ask", c, self._settings())).encode())
        for a in (self._U, self._Y, self._G, self._cheap):
            h.update(np.ascontiguousarray(a[:c]).tobytes())
        return h.digest()

    def _memo_key(self, key: str, c: int, values: np.ndarray) -> bytes:
        """Digest of everything a checkpoint fit depends on (data prefix, seed, settings)."""
        h = hashlib.blake2b(digest_size=20)
        h.update(repr((key, c, self.seed, self.nugget)).encode())
        h.update(np.ascontiguousarray(self._U[:c]).tobytes())
        h.update(np.ascontiguousarray(values[:c]).tobytes())
        return h.digest()

    def _fit(self, key: str, values: np.ndarray) -> Kriging | None:
        """Kriging model of ``values`` over the told designs, warm-started along the chain."""
        n = values.size
        theta = None
        key_id = sum(ord(c) * 31**i for i, c in enumerate(key))
        for c in _checkpoints(n):
            memo = self._memo_key(key, c, values)
            cached = _CHECKPOINT_THETA.get_fresh(memo)
            if cached is not None:
                theta = cached
                continue
            ok = np.isfinite(values[:c])
            if ok.sum() < 2:
                continue
            restarts = N_RESTARTS if c <= RESTART_LIMIT else 0
            model = Kriging(nugget=self.nugget).fit(
                self._U[:c][ok],
                values[:c][ok],
                theta0=theta,
                restarts=restarts,
                seed=_derived_seed(self.seed, c, key_id),
            )
            theta = model.theta_
            _CHECKPOINT_THETA.put(memo, theta)
        ok = np.isfinite(values)
        if ok.sum() < 2:
            return None
        last = _checkpoints(n)[-1] if n >= FIRST_CHECKPOINT else -1
        return Kriging(nugget=self.nugget).fit(
            self._U[ok],
            values[ok],
            theta0=theta,
            restarts=0 if theta is not None else N_RESTARTS,
            seed=_derived_seed(self.seed, n, key_id),
            optimize=theta is None or last != n,
        )

    def _models(self) -> tuple[list, list]:
        """Objective and constraint models of the told data (None where too few points)."""
        n = self._X.shape[0]
        if self._models_cache is None or self._models_cache[0] != n:
            objectives = [self._fit(key, self._modelled(v)) for key, v in self._targets()]
            constraints = [self._fit(f"g{k}", self._G[:, k]) for k in range(self.n_constraints)]
            self._models_cache = (n, objectives, constraints)
        return self._models_cache[1], self._models_cache[2]

    def trust(self) -> SurrogateTrust:
        """How far to trust the surrogates now: see :mod:`optimizer.trust`.

        One entry per fitted model: the objective (``index`` 0, or the
        weighted sum, or each of two objectives) and each expensive
        constraint.
        """
        with threadpool_limits(limits=1, user_api="blas"):
            objectives, constraints = self._models()
        names = self.space.names
        entries = [
            model_trust("objective", j, m, names) for j, m in enumerate(objectives) if m
        ] + [model_trust("constraint", k, m, names) for k, m in enumerate(constraints) if m]
        return SurrogateTrust(int(self._X.shape[0]), tuple(entries))

    # ----------------------------------------------------------------- ask

    def ask(self, n: int | None = None, pending=None) -> np.ndarray:
        """Next designs to evaluate, physical units, shape (n, d).

        Parameters
        ----------
        n : int, optional
            Number of designs (default ``batch_size``), e.g. the number of idle
            workers.
        pending : array_like, shape (p, d), optional
            Designs being evaluated but not told yet. They are never proposed
            again, and the surrogates treat them as observed at their predicted
            values so that no design is proposed right next to them. ``ask``
            keeps no record of what it returned: asking again before telling
            returns the same designs unless they are passed here.

        Returns
        -------
        ndarray
            Designs at least ``min_distance`` (unit cube) from every told,
            pending and other returned design, satisfying the cheap constraints
            when any satisfying design was found.

        Notes
        -----
        Linear algebra runs on one BLAS thread: the matrices are small, the
        cores belong to the simulations running alongside, and the result
        then does not depend on the thread count.
        """
        q = self.batch_size if n is None else int(n)
        if q < 1:
            raise ValueError("n must be >= 1")
        with threadpool_limits(limits=1, user_api="blas"):
            return self.space.from_unit(self._ask(q, pending))

    def _ask(self, q: int, pending) -> np.ndarray:
        """Unit-cube designs of :meth:`ask`; without pending designs, memoized with the
        largest expected improvement of the state."""
        d = self.space.dim
        P = (
            np.empty((0, d))
            if pending is None
            else self.space.to_unit(np.asarray(pending, dtype=float).reshape(-1, d))
        )
        key = self._state_key(self._X.shape[0]) if P.shape[0] == 0 else None
        memo = _ASKED.get_fresh(key) if key else None
        if memo is not None and q in memo["designs"]:
            return memo["designs"][q]
        rng = np.random.default_rng([self.seed, self._X.shape[0], P.shape[0]])
        picked, improvement = self._search(q, P, rng)
        if key:
            memo = memo or {"designs": {}, "improvement": improvement}
            memo["designs"][q] = picked
            _ASKED.put(key, memo)
        return picked

    def _search(self, q: int, P: np.ndarray, rng) -> tuple[np.ndarray, float]:
        """The batch (unit cube) and the largest expected improvement (share) found."""
        d = self.space.dim
        excluded = np.vstack([self._U, P])
        cheap_g = None
        if self.cheap_constraints is not None:

            def cheap_g(U):
                return np.atleast_2d(self.cheap_constraints(self.space.from_unit(U)))

        objective_models, constraint_models = self._models()
        if any(m is None for m in objective_models):
            return space_filling(q, d, rng, excluded, cheap_g), np.inf
        failed = ~np.all(np.isfinite(self._Y), axis=1)
        believed = np.vstack([self._U[failed], P])
        objective_models = [m.believe(believed) for m in objective_models]
        constraint_models = [m.believe(believed) if m else None for m in constraint_models]

        def pf(cmodels, U):
            if not cmodels:
                return np.ones(U.shape[0])
            stats = [
                m.predict(U) if m else (np.zeros(U.shape[0]), np.ones(U.shape[0]))
                for m in cmodels
            ]
            return probability_of_feasibility(
                np.column_stack([s[0] for s in stats]), np.column_stack([s[1] for s in stats])
            )

        args = (objective_models, constraint_models, P, q, excluded, rng, cheap_g, pf)
        if self.pareto_mode:
            return self._search_pareto(*args)
        return self._search_single(*args)

    def _seeds(self, feasible, values):
        """Unit-cube designs to seed the infill search around."""
        if feasible.any():
            return self._U[feasible]
        return self._U[np.isfinite(values)]

    def _search_single(self, models, cmodels, P, q, excluded, rng, cheap_g, pf):
        """WEIF x PF by a GA, batch by distinct optima under the kriging believer.

        With ``basin_restart``, every other iteration (the odd ones after the
        initial design) the search leaves out the basins that have stagnated
        (:meth:`_set_aside`) and measures the WEIF over the best value outside
        them; the even ones search everywhere over the best value found, so a
        basin set aside too early is still refined.
        """
        d = self.space.dim
        feasible = self.feasible
        values = self._modelled(self._targets()[0][1])
        usable = feasible & np.isfinite(values)
        if usable.any():
            f_min, span = float(np.min(values[usable])), float(np.ptp(values[usable]))
        elif self.n_constraints == 0:
            f_min, span = float(np.nanmin(values)), float(np.nanmax(values) - np.nanmin(values))
        else:
            f_min, span = None, 0.0
        w = self.w
        outside, f_ref, region = None, f_min, usable
        iteration = (self._X.shape[0] - self.n_initial) // self.batch_size
        if self.basin_restart and f_min is not None and iteration % 2 == 1:
            members = self._set_aside(models[0], values, usable)
            rest = usable & ~members
            if members.any() and rest.any():
                scale = np.exp(models[0].theta_)
                told = self._U / scale

                def outside(U):
                    nearest = np.argmin(scaled_distance(U / scale, told), axis=1)
                    return ~members[nearest]

                region, f_ref = rest, float(np.min(values[rest]))

        def criterion(model, cmodels_now):
            def score(U):
                feas = pf(cmodels_now, U)
                if f_ref is None:
                    return feas
                y, s = model.predict(U)
                value = np.maximum(weighted_expected_improvement(y, s, f_ref, w), 0.0) * feas
                # Where the WEIF underflows to 0 (far from any improvement) rank by the
                # standardized improvement u = (f_ref - y) / s instead, which orders the
                # expected improvement in that limit: a negative value increasing in u
                # and in the probability of feasibility, below every positive WEIF.
                u = (f_ref - y) / np.maximum(s, 1e-300)
                below = (u / (1.0 + np.abs(u)) - 1.0) * (2.0 - feas)
                value = np.where(value > 0.0, value, below)
                # inside a basin set aside: below every value outside (which exceed -4)
                return value if outside is None else np.where(outside(U), value, -5.0)

            return score

        def scorer(picked):
            cm = [m.believe(picked) if m else None for m in cmodels]
            return criterion(models[0].believe(picked), cm)

        if region.any():
            idx = np.flatnonzero(region)
            seeds = self._U[idx[np.argsort(values[idx], kind="stable")[:5]]]
        else:
            seeds = self._seeds(feasible, values)[:5]
        candidates = ga_candidates(
            scorer(np.empty((0, d))),
            d,
            rng,
            cheap_g,
            seeds=seeds,
            population=self.population,
            generations=self.generations,
        )
        picked = select_batch(candidates, q, scorer, excluded, rng, cheap_g, self.min_distance)
        if f_min is None:
            return picked, np.inf
        C = np.vstack([candidates, picked])
        y, s = models[0].predict(C)
        ei = expected_improvement(y, s, f_min) * pf(cmodels, C)
        return picked, float(np.max(ei)) / span if span > 0 else np.inf

    def _set_aside(self, model, values, usable) -> np.ndarray:
        """Mask of the told designs in basins that stagnated.

        EI judges improvement over the best value found, so once the
        incumbent's basin is exhausted it sees nothing anywhere else unless the
        model already predicts values below that best: a run whose initial
        design was lowest in a deceptive basin stays there (Jones 2001
        discusses this failure of EI with maximum-likelihood length scales),
        while the model near that basin's bottom keeps promising improvements
        of a millionth of the range. A basin is therefore set aside once the
        best value of the region searched improved by less than
        ``stop_tolerance`` of its magnitude over the last
        ``STAGNATION_ITERATIONS`` x d iterations (of the objective's range
        would be shift-invariant, but Branin's range, 308, would then call
        0.3 a stagnation, near its optimum 0.398) and the kriging predictor,
        minimized by L-BFGS-B from that best design, promises no more than that
        either (a basin still being descended is kept; measured with a restart
        on every iteration, without this test one Branin run in ten no longer
        came within 1 % of the optimum in 42 evaluations). The restart's
        iterations then search where the nearest told design (in length
        scales) is in no basin set aside, with the WEIF over the best value
        there, so the next-best basin is exploited as the first one was (a
        restart in the manner of trust-region methods that restart once their
        region has converged, Eriksson et al. 2019). Each region is searched
        for that many iterations before it can be set aside in turn.

        The basins are those of hill-valley clustering (Maree et al. 2018):
        every told design is linked to the nearest of its ``HILL_VALLEY_LINKS``
        nearest better designs (in length scales) with which it passes the
        hill-valley test on the kriging predictor (Ursem 1999: no point of the
        segment between them, here ``HILL_VALLEY_POINTS`` interior points, is
        predicted above the worse of the two, by more than ``stop_tolerance``
        of the range); a basin is a tree of these links, and the set-aside
        basin is the tree of the region's best design.

        The basins are found by replaying the iterations told so far, so they
        are a pure function of the told data (and of the current length
        scales).
        """
        d = self.space.dim
        window = STAGNATION_ITERATIONS * d * self.batch_size
        inside = np.zeros(values.size, dtype=bool)
        root, predicted = None, {}
        region_start = self.n_initial
        for c in self._iteration_starts():
            if c - region_start < window:
                continue
            ok = usable[:c] & ~inside[:c]
            before = ok.copy()
            before[c - window :] = False
            if not before.any():
                continue
            best = int(np.flatnonzero(ok)[np.argmin(values[:c][ok])])
            tolerance = self.stop_tolerance * abs(values[best])
            if float(np.min(values[:c][before])) - values[best] >= tolerance:
                continue
            if best not in predicted:
                # the predictor's descent from the best design, as a positive criterion
                # of order one (polish scales by the starting value)
                offset = values[best] + max(float(np.ptp(values[usable])), 1.0)
                u = polish(self._U[best], lambda U, o=offset: o - model.predict(U)[0])
                predicted[best] = values[best] - float(model.predict(u[None, :])[0][0])
            if predicted[best] < tolerance:
                if root is None:
                    span = float(np.ptp(values[usable]))
                    root = self._hill_valley_roots(model, values, usable, span)
                inside |= usable & (root == root[best])
                region_start = c
        return inside

    def _hill_valley_roots(self, model, values, usable, span) -> np.ndarray:
        """Root (best design) of every usable told design's hill-valley basin; -1 if unusable."""
        d = self.space.dim
        idx = np.flatnonzero(usable)
        idx = idx[np.argsort(values[idx], kind="stable")]
        scale = np.exp(model.theta_)
        U = self._U[idx] / scale
        dist = scaled_distance(U, U)
        t = np.arange(1, HILL_VALLEY_POINTS + 1) / (HILL_VALLEY_POINTS + 1)
        parent = np.arange(idx.size)
        for j in range(1, idx.size):
            better = np.argsort(dist[j, :j], kind="stable")[:HILL_VALLEY_LINKS]
            a, b = self._U[idx[j]], self._U[idx[better]]
            segment = a + t[None, :, None] * (b - a)[:, None, :]
            mean = model.predict(segment.reshape(-1, d))[0].reshape(better.size, t.size)
            passed = np.max(mean, axis=1) <= values[idx[j]] + self.stop_tolerance * span
            if passed.any():
                parent[j] = better[int(np.argmax(passed))]
        root = parent.copy()
        for j in range(idx.size):
            root[j] = root[parent[j]]
        out = np.full(values.size, -1)
        out[idx] = idx[root]
        return out

    def _front(self, models, P) -> np.ndarray:
        """Modelled objectives of the feasible told designs and the believed pending ones."""
        front = np.column_stack([self._modelled(self._Y[:, j]) for j in range(2)])
        front = front[self.feasible & np.all(np.isfinite(front), axis=1)]
        if P.shape[0]:
            front = np.vstack([front, np.column_stack([m.predict(P)[0] for m in models])])
        return front

    def _search_pareto(self, models, cmodels, P, q, excluded, rng, cheap_g, pf):
        """Pareto EGO: EHVI or the paper's two WEIFs; see ``infill``."""
        d = self.space.dim
        front = self._front(models, P)
        nd = front[non_dominated(front)] if front.shape[0] else front
        if nd.shape[0]:
            span = np.ptp(front, axis=0)
            reference = front.max(axis=0) + REFERENCE_MARGIN * np.where(span > 0, span, 1.0)
            box = float(np.prod(reference - nd.min(axis=0)))
        feasible = self.feasible
        seeds = self._seeds(feasible, self._targets()[0][1])
        if feasible.any():
            seeds = seeds[non_dominated(self._Y[feasible])]

        def ehvi(models_now, cmodels_now, front_now):
            def score(U):
                stats = [m.predict(U) for m in models_now]
                mean = np.column_stack([s[0] for s in stats])
                std = np.column_stack([s[1] for s in stats])
                gain = expected_hypervolume_improvement(mean, std, front_now, reference)
                return gain * pf(cmodels_now, U)

            return score

        if self.infill == "ehvi" and nd.shape[0]:

            def scorer(picked):
                if picked.shape[0] == 0:
                    return ehvi(models, cmodels, front)
                predicted = np.column_stack([m.predict(picked)[0] for m in models])
                return ehvi(
                    [m.believe(picked) for m in models],
                    [m.believe(picked) if m else None for m in cmodels],
                    np.vstack([front, predicted]),
                )

            candidates = ga_candidates(
                scorer(np.empty((0, d))),
                d,
                rng,
                cheap_g,
                seeds=seeds,
                population=self.population,
                generations=self.generations,
            )
            picked = select_batch(
                candidates, q, scorer, excluded, rng, cheap_g, self.min_distance,
                monotone=not any(cmodels),
            )
        else:
            w = self.w
            f_mins = [float(np.min(nd[:, j])) if nd.shape[0] else None for j in range(2)]

            def weif(model, f_min):
                def score(U):
                    if f_min is None:
                        return pf(cmodels, U)
                    y, s = model.predict(U)
                    value = weighted_expected_improvement(y, s, f_min, w)
                    return np.maximum(value, 0.0) * pf(cmodels, U)

                return score

            candidates, F = nsga2_pareto_set(
                [weif(m, f) for m, f in zip(models, f_mins, strict=True)],
                d,
                rng,
                cheap_g,
                seeds=seeds,
                population=self.population,
                generations=self.generations,
            )
            weif_front = non_dominated(-F)
            picked = select_spread(
                candidates[weif_front], F[weif_front], q, excluded, rng, cheap_g, self.min_distance
            )
        if not nd.shape[0]:
            return picked, np.inf
        C = np.vstack([candidates, picked])
        return picked, float(np.max(ehvi(models, cmodels, front)(C))) / box

    # -------------------------------------------------------------- results

    def best(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Best feasible told design and its objectives, or None if none is feasible.

        With two objectives this is the best of the weighted sum (weighted-sum
        mode) or raises ValueError (Pareto mode: use :meth:`pareto`).

        Returns
        -------
        x : ndarray, shape (d,)
        y : ndarray, shape (n_objectives,)
        """
        if self.pareto_mode:
            raise ValueError("two objectives without objective_weight: use pareto()")
        feasible = self.feasible
        if not feasible.any():
            return None
        f = np.where(feasible, self._targets()[0][1], np.inf)
        i = int(np.argmin(f))
        return self._X[i].copy(), self._Y[i].copy()

    def pareto(self) -> tuple[np.ndarray, np.ndarray]:
        """Non-dominated feasible told designs (two objectives).

        Returns
        -------
        X : ndarray, shape (p, d)
        Y : ndarray, shape (p, 2)
        """
        if self.n_objectives != 2:
            raise ValueError("pareto() needs two objectives")
        idx = np.flatnonzero(self.feasible)
        front = idx[non_dominated(self._Y[idx])]
        return self._X[front].copy(), self._Y[front].copy()
