"""Speed of one trimmed passive evaluation (``python -m benchmarks.simulator``), JSON on stdout.

Measures on one core the median wall and CPU time (the process's, which
other work on a shared machine changes less) of ``simulator.evaluate`` for
the baseline (a cold start, repeated) and for random in-bound designs (which
start from the baseline's trim, computed once per process and not counted),
with the revolutions each took, the time per revolution, the compiled
march alone (one revolution of the trimmed baseline, median of repeated
calls, in the calling thread's CPU time, which other work on the machine
changes less than the wall time), a cProfile of one baseline evaluation (top
functions by own time), and the load average of the machine (the timings
are only as good as the core was free). Goals:
random in-bound designs <= 0.15 s (0.1 s), the baseline's revolutions to
trim <= 19.
"""

import argparse
import cProfile
import io
import json
import os
import pstats
import statistics
import time

import numpy as np


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--marches", type=int, default=30,
                        help="revolutions of the compiled march timed alone")
    args = parser.parse_args(argv)
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    from simulator.config import Config
    from simulator.design import STRUCTURAL_VARIABLES
    from simulator.evaluate import baseline_start, evaluate, evaluate_detailed
    from simulator.rotor import kernels
    from simulator.rotor.setup import pitch_inputs

    evaluate(None, None)  # compile the numba kernels
    base_times, base_cpu, base_revs = [], [], []
    for _ in range(args.repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        result = evaluate(None, None)
        base_times.append(time.perf_counter() - t0)
        base_cpu.append(time.process_time() - c0)
        base_revs.append(result.trim["revolutions"])
    baseline_start(Config())
    rng = np.random.default_rng(args.seed)
    times, cpu, revs, failed = [], [], [], []
    for _ in range(args.designs):
        design = {v.name: float(rng.uniform(v.lower, v.upper)) for v in STRUCTURAL_VARIABLES}
        t0, c0 = time.perf_counter(), time.process_time()
        out = evaluate(design, None)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        revs.append(out.trim["revolutions"] if out.trim else 0)
        if not out.converged:
            failed.append(out.reason)
    details = evaluate_detailed(None, None)[1]
    setup, trim = details.setup, details.trim
    n = setup.steps_per_rev
    pitch = pitch_inputs(setup, trim.controls)
    march_s = []
    for _ in range(args.marches):
        t0 = time.thread_time()
        kernels.march(trim.revolution.y_start, n, n, setup.substeps, setup.kernel, pitch,
                      setup.inflow_kernel, setup.layout)
        march_s.append(time.thread_time() - t0)
    prof = cProfile.Profile()
    prof.enable()
    evaluate(None, None)
    prof.disable()
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(8)
    top = [line.strip() for line in buf.getvalue().splitlines() if "(" in line and "/" in line]
    print(json.dumps({
        "baseline_median_s": statistics.median(base_times),
        "baseline_median_cpu_s": statistics.median(base_cpu),
        "baseline_revolutions": base_revs[0],
        "seconds_per_revolution": statistics.median(base_times) / base_revs[0],
        "random_designs": args.designs,
        "random_median_s": statistics.median(times),
        "random_median_cpu_s": statistics.median(cpu),
        "random_cpu_s": cpu,
        "random_median_revolutions": statistics.median(revs),
        "random_revolutions": revs,
        "random_seconds_per_revolution": statistics.median(
            t / r for t, r in zip(times, revs, strict=True) if r),
        "not_converged": failed,
        "march_cpu_ms_per_revolution_median": 1e3 * statistics.median(march_s),
        "march_cpu_ms_per_revolution_min": 1e3 * min(march_s),
        "goal_s": {"random_median": 0.15, "random_median_stretch": 0.1},
        "goal_baseline_revolutions": 19,
        "load_average_1_5_15": os.getloadavg(),
        "profile_top_tottime": top[:8],
    }, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
