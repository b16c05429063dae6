"""EGO ask/tell: never repeats, pending points, failures, constraints, reproducibility."""

import numpy as np
import pytest

from optimizer import EGO, DesignSpace, minimize, problems
from optimizer import ego as ego_module

SMALL = {"population": 16, "generations": 8}


def _min_distance(A, B):
    return np.min(np.linalg.norm(A[:, None, :] - B[None, :, :], axis=2))


@pytest.fixture
def branin():
    return problems.get("branin")


def _started(p, seed=0, **kw):
    ego = EGO(p.space, seed=seed, n_initial=10, **SMALL, **kw)
    X = ego.initial_design()
    ego.tell(X, p(X))
    return ego


def test_ask_returns_distinct_new_designs_inside_the_bounds(branin):
    ego = _started(branin)
    X = ego.ask()
    assert X.shape == (4, 2)
    U = branin.space.to_unit(X)
    assert np.all((U >= 0) & (U <= 1))
    assert _min_distance(U, ego.space.to_unit(ego.X)) >= ego.min_distance
    pairwise = np.linalg.norm(U[:, None] - U[None], axis=2) + np.eye(4)
    assert pairwise.min() >= ego.min_distance


def test_ask_never_repeats_over_a_run(branin):
    ego = _started(branin, batch_size=3)
    for _ in range(4):
        X = ego.ask()
        ego.tell(X, branin(X))
    U = branin.space.to_unit(ego.X)
    d = np.linalg.norm(U[:, None] - U[None], axis=2) + np.eye(len(U))
    assert d.min() >= ego.min_distance


def test_pending_designs_are_not_proposed_again(branin):
    ego = _started(branin)
    first = ego.ask(n=3)
    second = ego.ask(n=5, pending=first)
    assert second.shape == (5, 2)
    sp = branin.space
    assert _min_distance(sp.to_unit(second), sp.to_unit(first)) >= ego.min_distance
    # the pending designs change what is asked (the surrogates believe them)
    assert not np.allclose(ego.ask(n=3), ego.ask(n=3, pending=first[:1]))


def test_same_seed_and_data_give_the_same_designs(branin):
    a, b = _started(branin, seed=4), _started(branin, seed=4)
    np.testing.assert_array_equal(a.ask(), b.ask())
    np.testing.assert_array_equal(a.ask(), a.ask())  # no hidden random state drift
    assert not np.array_equal(a.ask(), _started(branin, seed=5).ask())


def test_the_blas_thread_count_does_not_change_the_proposals(branin):
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=2, user_api="blas"):
        two = _started(branin, seed=6).ask()
    ego_module._ASKED.clear()
    np.testing.assert_array_equal(_started(branin, seed=6).ask(), two)


def test_a_restarted_optimizer_resumes_exactly(branin):
    live = _started(branin, batch_size=2)
    for _ in range(3):
        X = live.ask()
        live.tell(X, branin(X))
    expected = live.ask()
    ego_module._CHECKPOINT_THETA.clear()  # a new process: nothing memoized
    restarted = EGO(branin.space, seed=0, n_initial=10, batch_size=2, **SMALL)
    restarted.tell(live.X, live.Y)  # all stored evaluations in one call
    np.testing.assert_array_equal(restarted.ask(), expected)
    assert restarted.w == live.w


def test_failed_evaluations_are_infeasible_and_not_modelled(branin):
    ego = _started(branin)
    X = ego.ask()
    Y = branin(X)
    Y[:2] = np.nan
    ego.tell(X, Y)
    assert ego.feasible.sum() == len(ego.X) - 2
    x, y = ego.best()
    assert np.isfinite(y).all()
    nxt = ego.ask()
    sp = branin.space
    assert _min_distance(sp.to_unit(nxt), sp.to_unit(X[:2])) >= ego.min_distance


def test_all_failed_still_asks_space_filling_designs(branin):
    ego = EGO(branin.space, n_initial=4, **SMALL)
    X = ego.initial_design()
    ego.tell(X, np.full((4, 1), np.nan))
    assert ego.best() is None
    assert ego.ask().shape == (4, 2)


def test_cheap_constraints_are_satisfied_by_asked_designs(branin):
    def cheap(X):  # x1 + x2 <= 5 (physical units)
        return (X[:, 0] + X[:, 1] - 5.0)[:, None]

    ego = _started(branin, cheap_constraints=cheap)
    X = ego.ask(n=6)
    assert np.all(cheap(X) <= 0)
    x, _ = ego.best()
    assert cheap(x[None])[0, 0] <= 0


def test_expensive_constraint_best_is_feasible():
    p = problems.get("branin")

    def g(X):  # feasible only for x1 >= 2
        return (2.0 - X[:, 0])[:, None]

    ego = EGO(p.space, n_constraints=1, n_initial=12, **SMALL)
    X = ego.initial_design()
    ego.tell(X, p(X), g(X))
    for _ in range(3):
        X = ego.ask()
        ego.tell(X, p(X), g(X))
    x, _ = ego.best()
    assert g(x[None])[0, 0] <= 0
    with pytest.raises(ValueError):
        ego.tell(X, p(X))  # G missing


def test_weight_schedule_and_the_papers_stopping_rule():
    space = DesignSpace(names=["x"], lower=[0.0], upper=[1.0])
    ego = EGO(space, batch_size=2, n_initial=2, stopping="paper")
    ego.tell([[0.1], [0.9]], [3.0, 2.0])
    assert ego.w == 0.2 and not ego.converged
    ego.tell([[0.2], [0.3]], [1.0, 5.0])  # improves: stay global
    assert ego.w == 0.2
    ego.tell([[0.4], [0.5]], [1.5, 1.0])  # no improvement: switch to local
    assert ego.w == 0.8 and not ego.converged
    ego.tell([[0.6], [0.7]], [0.5, 4.0])  # improves at w = 0.8
    assert not ego.converged
    ego.tell([[0.65], [0.75]], [0.6, 0.7])  # fails at w = 0.8: stop
    assert ego.converged
    assert ego.stop_reason.startswith("paper's rule: an iteration of 2 designs at w = 0.8")


def test_weighted_sum_and_pareto_modes():
    p = problems.get("zdt1", dim=3)
    ws = EGO(p.space, n_objectives=2, objective_weight=0.25, n_initial=12, **SMALL)
    X = ws.initial_design()
    ws.tell(X, p(X))
    x, y = ws.best()
    F = p(X)
    assert 0.25 * y[0] + 0.75 * y[1] == pytest.approx(np.min(0.25 * F[:, 0] + 0.75 * F[:, 1]))

    par = EGO(p.space, n_objectives=2, n_initial=12, **SMALL)
    par.tell(X, F)
    new = par.ask()
    assert new.shape == (4, 3)
    par.tell(new, p(new))
    PX, PY = par.pareto()
    Y = par.Y
    for y in PY:
        assert not np.any(np.all(Y <= y, axis=1) & np.any(Y < y, axis=1))
    with pytest.raises(ValueError):
        par.best()


def test_minimize_improves_on_the_initial_design(branin):
    res = minimize(branin, branin.space, budget=24, n_initial=12, batch_size=4, **SMALL)
    assert res.n_evaluations == 24
    assert res.y[0] < np.min(res.Y[:12, 0])
    assert res.y[0] < 1.05 * branin.optimum + 0.5


def test_minimize_with_an_expensive_constraint_and_a_transform():
    p = problems.get("goldstein_price")

    def fun(X):  # feasible only for x2 <= 0
        return p(X), X[:, 1:2]

    res = minimize(
        fun,
        p.space,
        budget=20,
        n_initial=12,
        n_constraints=1,
        objective_transform=np.log,
        **SMALL,
    )
    assert res.n_evaluations == 20 and res.x[1] <= 0
    feasible = res.X[:, 1] <= 0
    assert res.y[0] == pytest.approx(np.min(res.Y[feasible, 0]))


def test_pareto_iterations_improve_when_they_extend_the_front():
    space = DesignSpace(names=["x"], lower=[0.0], upper=[1.0])
    ego = EGO(space, n_objectives=2, batch_size=1, n_initial=2, stopping="paper")
    ego.tell([[0.1], [0.9]], [[1.0, 3.0], [3.0, 1.0]])
    ego.tell([[0.5]], [[2.0, 2.0]])  # a new non-dominated point: improves
    assert ego.w == 0.2
    ego.tell([[0.6]], [[2.5, 2.5]])  # dominated: switch to local
    assert ego.w == 0.8 and not ego.converged
    ego.tell([[0.7]], [[3.0, 3.0]])  # dominated at w = 0.8: stop
    assert ego.converged
    X, Y = ego.pareto()
    np.testing.assert_array_equal(Y, [[1.0, 3.0], [3.0, 1.0], [2.0, 2.0]])


def _bumpy(X):
    return (X[:, 0] - 0.3) ** 2 + 0.1 * np.sin(10 * X[:, 0])  # minimum -0.0755926 at 0.44237


def test_the_learned_rule_stops_at_the_optimum_and_says_why():
    space = DesignSpace(names=["x"], lower=[0.0], upper=[1.0])
    res = minimize(_bumpy, space, budget=40, n_initial=5, batch_size=1, **SMALL)
    assert res.converged and res.n_evaluations < 40
    assert res.stop_reason.startswith("learned: the largest expected improvement")
    assert res.y[0] == pytest.approx(-0.0755926, abs=1e-4)
    # the rule reads only the told data: a new process rebuilt from them agrees
    ego_module._ASKED.clear()
    ego_module._CHECKPOINT_THETA.clear()
    rebuilt = EGO(space, n_initial=5, batch_size=1, **SMALL)
    rebuilt.tell(res.X, res.Y)
    assert rebuilt.stop_reason == res.stop_reason
    assert len(rebuilt.learning_curve()) == res.n_evaluations - 5 + 1
    # one iteration short of the rule, it does not stop
    assert EGO(space, n_initial=5, batch_size=1, **SMALL).stop_reason is None
    shorter = EGO(space, n_initial=5, batch_size=1, stop_patience=100, **SMALL)
    shorter.tell(res.X, res.Y)
    assert not shorter.converged


def test_budget_stopping_spends_the_whole_budget():
    space = DesignSpace(names=["x"], lower=[0.0], upper=[1.0])
    res = minimize(
        _bumpy, space, budget=12, n_initial=5, batch_size=1, stopping="budget", **SMALL
    )
    assert res.n_evaluations == 12 and not res.converged
    assert res.stop_reason == "budget of 12 evaluations reached"
    assert res.trust.models[0].n == 12


def test_unknown_infill_or_stopping_is_refused(branin):
    with pytest.raises(ValueError, match="infill"):
        EGO(branin.space, infill="nsga")
    with pytest.raises(ValueError, match="stopping"):
        EGO(branin.space, stopping="never")


@pytest.mark.parametrize("infill", ["ehvi", "pareto-weif"])
def test_pareto_batches_are_distinct_feasible_and_resume_exactly(infill):
    p = problems.get("zdt1", dim=3)

    def cheap(X):  # x1 <= 0.9
        return (X[:, 0] - 0.9)[:, None]

    def started():
        ego = EGO(p.space, n_objectives=2, n_initial=12, infill=infill, seed=3,
                  cheap_constraints=cheap, **SMALL)
        X = ego.initial_design()
        ego.tell(X, p(X))
        return ego

    live = started()
    for _ in range(2):
        X = live.ask()
        assert np.all(cheap(X) <= 0)
        live.tell(X, p(X))
    U = p.space.to_unit(live.X)
    d = np.linalg.norm(U[:, None] - U[None], axis=2) + np.eye(len(U))
    assert d.min() >= live.min_distance
    expected = live.ask()
    ego_module._ASKED.clear()
    ego_module._CHECKPOINT_THETA.clear()
    restarted = EGO(p.space, n_objectives=2, n_initial=12, infill=infill, seed=3,
                    cheap_constraints=cheap, **SMALL)
    restarted.tell(live.X, live.Y)
    np.testing.assert_array_equal(restarted.ask(), expected)


def test_ehvi_spreads_the_batch_along_the_zdt1_front():
    # 3 variables, 12 initial designs and 6 batches of 4: the non-dominated set
    # reaches both ends of the front (f1 from 0 to 1 at g = 1)
    p = problems.get("zdt1", dim=3)
    res = minimize(p, p.space, budget=36, n_initial=12, n_objectives=2, stopping="budget", seed=1)
    f1 = res.pareto_Y[:, 0]
    assert f1.min() < 0.05 and f1.max() > 0.9
    g = 1 + 9 * np.mean(res.pareto_X[:, 1:], axis=1)
    assert np.median(g) < 1.01


def _two_wells(X):
    """A broad well of depth 1 at (0.3, 0.3), a narrow one of depth 1.3 at (0.8, 0.8)
    and a hill of height 0.5 between them."""
    a = np.sum((X - 0.3) ** 2, axis=1)
    b = np.sum((X - 0.8) ** 2, axis=1)
    c = np.sum((X - 0.55) ** 2, axis=1)
    return -np.exp(-a / 0.02) - 1.3 * np.exp(-b / 0.005) + 0.5 * np.exp(-c / 0.01)


def test_a_stagnated_basin_is_set_aside_and_the_search_goes_elsewhere():
    space = DesignSpace(names=["x", "y"], lower=[0, 0], upper=[1, 1])
    rng = np.random.default_rng(1)
    # an initial design that never sees the deep well: most of it in the broad well's
    # basin, one design on the hill and three beyond it
    X0 = np.vstack(
        [0.45 * rng.random((6, 2)), [[0.55, 0.55], [0.75, 0.95], [0.95, 0.7], [0.9, 0.9]]]
    )
    # then iterations of one design at and around the broad well's bottom: the best
    # value stays -1 from the first of them on
    X1 = np.vstack([[0.3, 0.3], 0.3 + 0.03 * rng.standard_normal((10, 2))])
    ego = EGO(space, batch_size=1, seed=0, n_initial=10, **SMALL)
    ego.tell(X0, _two_wells(X0))
    ego.tell(X1[:4], _two_wells(X1[:4]))
    # the window is 2 iterations per variable: 4 iterations, the first of which improved
    assert not ego._set_aside(ego._models()[0][0], ego.Y[:, 0], ego.feasible).any()
    ego.tell(X1[4:], _two_wells(X1[4:]))
    model = ego._models()[0][0]
    members = ego._set_aside(model, ego.Y[:, 0], ego.feasible)
    assert members[10:].all() and not members[7:10].any()
    # 11 iterations after the initial design: an odd one searches outside the basin
    u = space.to_unit(ego.ask())
    scale = np.exp(model.theta_)
    nearest = np.argmin(np.linalg.norm((space.to_unit(ego.X) - u) / scale, axis=1))
    assert not members[nearest]
