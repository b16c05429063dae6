"""Speed of the modal analysis and of the cheap constraints (``python -m benchmarks.modal``).

Prints JSON with medians of the CPU time, on one core, and the load average:

1. The reference path per design: spanwise properties, assembly, eigenproblem
   and mode shapes (``blade_modes``) plus ``cheap_constraints``.
2. The fast path per design: ``cheap_constraints_batch`` on one design at a
   time, and on a batch of ``--batch`` designs (time / designs).
3. An EGO ask of two designs on the rotor's 15 variables after 150 told
   designs, two objectives as a weighted sum: with the eight cheap
   constraints kriged like the two expensive ones (ten constraint models),
   and with them exact in the infill search (two constraint models). The
   objectives and the two expensive constraints are smooth made-up functions
   of the design (the surrogates' cost does not depend on them); the cheap
   constraints are the real ones. Goal: one design <= 1 ms.
"""

import argparse
import json
import os
import statistics
import time

import numpy as np


def _median_time(fn, repeats: int) -> float:
    """Median CPU time of ``fn`` (process time: on a shared machine the wall time
    also counts the time the process waits for a core)."""
    times = []
    for _ in range(repeats):
        t = time.process_time()
        fn()
        times.append(time.process_time() - t)
    return statistics.median(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=20, help="designs timed one at a time")
    parser.add_argument("--batch", type=int, default=500)
    parser.add_argument("--told", type=int, default=150)
    parser.add_argument("--skip-ask", action="store_true")
    args = parser.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from threadpoolctl import threadpool_limits

    from optimizer import EGO, DesignSpace
    from simulator.config import Config
    from simulator.constraints import cheap_constraints, cheap_constraints_batch
    from simulator.design import STRUCTURAL_NAMES, STRUCTURAL_VARIABLES
    from simulator.structure.modes import blade_modes
    from simulator.structure.scan import latin_hypercube_designs

    config = Config()
    X = latin_hypercube_designs(max(args.designs, args.told, args.batch), seed=1)
    designs = [dict(zip(STRUCTURAL_NAMES, x, strict=True)) for x in X[: args.designs]]
    out = {"designs": args.designs, "batch": args.batch}
    with threadpool_limits(limits=1):
        cheap_constraints_batch(config, X[:2])  # mesh cache and imports

        def reference(d):
            return cheap_constraints(blade_modes(config, d), config, d)

        out["reference_ms"] = 1e3 * statistics.median(
            _median_time(lambda d=d: reference(d), 1) for d in designs)
        out["fast_single_ms"] = 1e3 * statistics.median(
            _median_time(lambda d=d: cheap_constraints_batch(config, [d]), 5) for d in designs)
        batch = X[: args.batch]
        out["fast_batch_ms_per_design"] = 1e3 * _median_time(
            lambda: cheap_constraints_batch(config, batch), 3) / len(batch)

        if not args.skip_ask:
            told = X[: args.told]
            cheap = cheap_constraints_batch(config, told)
            lower = np.array([v.lower for v in STRUCTURAL_VARIABLES])
            upper = np.array([v.upper for v in STRUCTURAL_VARIABLES])
            u = (told - lower) / (upper - lower)
            Y = np.column_stack([1.0 + np.sin(3 * u[:, :5]).sum(1), 2.0 + (u[:, 5:] ** 2).sum(1)])
            expensive = np.column_stack([u[:, 0] - 0.9, u[:, 12] - 0.95])
            space = DesignSpace(names=STRUCTURAL_NAMES, lower=tuple(lower), upper=tuple(upper))
            for label, G, exact in (("kriged", np.hstack([expensive, cheap]), None),
                                    ("exact", expensive,
                                     lambda Z: cheap_constraints_batch(config, Z))):
                ego = EGO(space, n_objectives=2, n_constraints=G.shape[1], batch_size=2, seed=3,
                          n_initial=args.told, objective_weight=0.5, cheap_constraints=exact)
                ego.tell(told, Y, G)
                t = time.perf_counter()
                ego.ask(2)
                out[f"ask_{label}_s"] = time.perf_counter() - t
                out[f"ask_{label}_models"] = 1 + G.shape[1]
    out["load_average"] = os.getloadavg()
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
