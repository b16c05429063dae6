"""Speed of one HHC-controlled evaluation (``python -m benchmarks.control``), JSON on stdout.

Measures on one core the median wall and CPU time (the process's) of ``simulator.evaluate(baseline,
control={"w_alpha": W})`` for W_alpha = 1 (repeated), 0.5 and 0, and for
nearby designs (the baseline with small random changes) at W_alpha = 1.
Computed once per process and not counted in those medians, but reported:
the baseline's trim (the warm start of every design) and the baseline's
HHC transfer matrix with its trim sensitivities (the starting T and the
warm start of every plant call). Each evaluation also reports its plant
calls and the revolutions they marched (every re-trim of the flap's plant,
the identification's included), which the machine's load does not change.
Goal: nearby designs <= 1.5 s.
"""

import argparse
import json
import os
import statistics
import time

import numpy as np


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--designs", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    from simulator.config import Config
    from simulator.control import plant as control_plant
    from simulator.design import STRUCTURAL_VARIABLES, baseline_design
    from simulator.evaluate import baseline_start, baseline_transfer, evaluate

    marched = []
    solve = control_plant.solve

    def counted_solve(*a, **k):
        trim = solve(*a, **k)
        marched.append(trim.revolutions)
        return trim

    control_plant.solve = counted_solve  # counts the revolutions of every plant call
    t0 = time.perf_counter()
    evaluate(None, None)
    compile_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    baseline_start(Config())
    start_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    baseline_transfer(Config())
    transfer_s = time.perf_counter() - t0

    def timed(design, w):
        marched.clear()
        t, c = time.perf_counter(), time.process_time()
        r = evaluate(design, None, control={"w_alpha": w})
        return (time.perf_counter() - t, r, (len(marched), sum(marched)),
                time.process_time() - c)

    runs = [timed(None, 1.0) for _ in range(args.repeats)]
    per_weight = {}
    for w in (0.5, 0.0):
        per_weight[w] = timed(None, w)
    rng = np.random.default_rng(args.seed)
    base = baseline_design()
    nearby = []
    for _ in range(args.designs):
        design = {}
        for v in STRUCTURAL_VARIABLES:
            span = 0.05 * (v.upper - v.lower)
            design[v.name] = float(np.clip(base[v.name] + rng.uniform(-span, span),
                                           v.lower, v.upper))
        nearby.append(timed(design, 1.0))

    def summary(t, r, plant, cpu):
        c = r.control or {}
        unc = c.get("uncontrolled", {})
        return {
            "wall_s": t,
            "cpu_s": cpu,
            "plant_calls": plant[0],
            "plant_revolutions": plant[1],
            "converged": r.converged,
            "iterations": c.get("iterations"),
            "final_trim_revolutions": r.trim["revolutions"] if r.trim else None,
            "max_deflection_deg": c.get("max_deflection_deg"),
            "J_V_reduction": (1.0 - r.objectives["vibration"] / unc["vibration"]
                              if r.objectives and unc else None),
            "J_P_reduction": (1.0 - r.objectives["power"] / unc["power"]
                              if r.objectives and unc else None),
        }

    print(json.dumps({
        "baseline_hhc_median_s": statistics.median(t for t, _, _, _ in runs),
        "baseline_hhc_median_cpu_s": statistics.median(c for _, _, _, c in runs),
        "goal_nearby_designs_s": 1.5,
        "baseline_w_alpha_1": summary(*runs[0]),
        "baseline_w_alpha_0.5": summary(*per_weight[0.5]),
        "baseline_w_alpha_0": summary(*per_weight[0.0]),
        "nearby_designs_median_s": statistics.median(t for t, _, _, _ in nearby),
        "nearby_designs_median_cpu_s": statistics.median(c for _, _, _, c in nearby),
        "nearby_designs_median_plant_revolutions": statistics.median(p[1] for _, _, p, _ in
                                                                     nearby),
        "nearby_designs": [summary(*run) for run in nearby],
        "once_per_process_s": {"first_evaluation_with_compile": compile_s,
                               "baseline_trim_start": start_s,
                               "baseline_transfer": transfer_s},
        "numba_threads": os.environ["NUMBA_NUM_THREADS"],
        "load_average_1_5_15": os.getloadavg(),
    }, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
