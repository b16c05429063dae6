"""Batch selection: the lazy greedy gives the greedy batch of a criterion that never rises."""

import numpy as np

from optimizer.acquisition import expected_hypervolume_improvement
from optimizer.infill import select_batch
from optimizer.kriging import Kriging
from optimizer.pareto import non_dominated
from optimizer.problems import get


def test_lazy_greedy_picks_the_same_ehvi_batch_as_the_full_greedy():
    p = get("zdt1", dim=3)
    rng = np.random.default_rng(3)
    U = rng.random((30, 3))
    Y = p(p.space.from_unit(U))
    models = [Kriging().fit(U, Y[:, j]) for j in range(2)]
    front = Y[non_dominated(Y)]
    reference = Y.max(axis=0) + 0.1 * np.ptp(Y, axis=0)

    def scorer(picked):
        believed = [m.believe(picked) for m in models]
        predicted = np.column_stack([m.predict(picked)[0] for m in models])
        now = np.vstack([front, predicted]) if picked.shape[0] else front

        def score(C):
            stats = [m.predict(C) for m in believed]
            mean = np.column_stack([s[0] for s in stats])
            std = np.column_stack([s[1] for s in stats])
            return expected_hypervolume_improvement(mean, std, now, reference)

        return score

    candidates = rng.random((3000, 3))
    batches = [
        select_batch(
            candidates, 8, scorer, U, np.random.default_rng(0), monotone=lazy, chunk=64
        )
        for lazy in (False, True)
    ]
    np.testing.assert_array_equal(batches[0], batches[1])
