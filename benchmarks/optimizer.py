"""Benchmark of the EGO optimizer against published counts and peers at equal budgets.

Prints a markdown table and the same numbers as JSON, in one run:

1. Branin, Goldstein-Price, Hartman 3, Hartman 6 (Dixon-Szego domains):
   evaluations until the best value is within 1 % of the known optimum
   (median over seeds; initial Latin hypercube of 10 d points as in Jones,
   Schonlau & Welch 1998), against the counts they report for EGO, SMT's EGO
   (expected improvement, KRG surrogate, same initial design) and random search
   with the same budget.
   Each EGO run also records where its learned stopping rule would have
   ended it.
2. ZDT1, ZDT2, ZDT3 with 6 variables and 100 evaluations: hypervolume at the
   reference point (1.1, 1.1) and the share of the true front's f1 range that
   the non-dominated set spans, for Pareto EGO by expected hypervolume
   improvement (the default) and by the paper's two WEIFs, against pymoo's
   NSGA-II, random search and, when the optional ``bench`` extra (BoTorch) is
   installed, BoTorch's qLogNEHVI.
3. Stopping: Branin with 10 initial designs, batches of 2 and a budget of 30
   (the service's pattern with two workers), under the learned and the
   paper's rules.
4. Overhead: fit the surrogate and propose a batch of 8 at n = 500, d = 16;
   the trust report at the same size.
5. Ask speed of the asynchronous service: CPU time of an EHVI ask of 8, 16
   and 24 designs on ZDT1 (6 variables) at about 100 told designs, asked as
   the service asks (a new EGO told every evaluation, with designs pending).

Usage::

    .venv/bin/python benchmarks/optimizer.py                 # defaults (10 seeds)
    .venv/bin/python benchmarks/optimizer.py --seeds 3 --skip smt botorch
"""

import argparse
import importlib.util
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np

# Run as a script, this file's folder comes first on sys.path and its name would
# shadow the optimizer package: drop that entry before importing it.
sys.path = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]

from optimizer import EGO, DesignSpace, problems  # noqa: E402
from optimizer.pareto import hypervolume, non_dominated  # noqa: E402

#: EGO evaluation counts of Jones, Schonlau & Welch (1998) as commonly cited
#: (initial design of 10 d points included; their stopping rule, EI < 1 % of
#: the best value, not a target on the true optimum).
JONES_1998 = {"branin": 28, "goldstein_price": 32, "hartmann3": 35, "hartmann6": 121}
#: Output transforms (monotone) applied before kriging, for EGO and SMT alike:
#: Goldstein-Price spans six decades over its domain, and Jones et al. model its log.
TRANSFORMS = {"goldstein_price": (np.log, np.exp)}
SINGLE = ("branin", "goldstein_price", "hartmann3", "hartmann6")
MULTI = ("zdt1", "zdt2", "zdt3")
REFERENCE = np.array([1.1, 1.1])


def _reached(values: np.ndarray, optimum: float, tol: float = 0.01) -> int | None:
    """Evaluations until the running best is within ``tol`` (relative) of ``optimum``."""
    hit = np.flatnonzero(np.abs(np.minimum.accumulate(values) - optimum) <= tol * abs(optimum))
    return int(hit[0]) + 1 if hit.size else None


def run_ego_single(p, budget, seed, batch_size, population, generations):
    """Objective values in order, and the evaluations after which the learned rule stops."""
    ego = EGO(
        p.space,
        batch_size=batch_size,
        seed=seed,
        n_initial=10 * p.dim,
        population=population,
        generations=generations,
        objective_transform=TRANSFORMS.get(p.name, (None, None))[0],
    )
    X = ego.initial_design()
    ego.tell(X, p(X))
    stop = None
    while ego.X.shape[0] < budget:
        if stop is None and ego.converged:
            stop = ego.X.shape[0]
        X = ego.ask(n=min(batch_size, budget - ego.X.shape[0]))
        ego.tell(X, p(X))
    return ego.Y[:, 0], stop


def run_smt_single(p, budget, seed):
    from smt.applications import EGO as SmtEGO
    from smt.design_space import DesignSpace as SmtSpace
    from smt.surrogate_models import KRG

    forward, inverse = TRANSFORMS.get(p.name, (lambda y: y, lambda y: y))
    xdoe = EGO(p.space, seed=seed, n_initial=10 * p.dim).initial_design()
    limits = np.column_stack([p.lower, p.upper])
    ego = SmtEGO(
        n_iter=budget - xdoe.shape[0],
        criterion="EI",
        xdoe=xdoe,
        surrogate=KRG(design_space=SmtSpace(limits), print_global=False),
        seed=seed,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _, _, _, _, y = ego.optimize(fun=lambda X: forward(p(X)[:, :1]))
    return inverse(np.asarray(y).reshape(-1))


def run_random_single(p, budget, seed):
    rng = np.random.default_rng(seed)
    return p(p.space.from_unit(rng.random((budget, p.dim))))[:, 0]


def _summary(runs, optimum, seconds, stops=None):
    counts = [_reached(v, optimum) for v in runs]
    hit = [c for c in counts if c is not None]
    # a run that never reached the target counts as more than the budget
    median = float(np.median([np.inf if c is None else c for c in counts]))
    return {
        "evals_to_1pct": counts,
        "median_evals_to_1pct": median if np.isfinite(median) else None,
        "reached": f"{len(hit)}/{len(counts)}",
        "median_best": float(np.median([np.min(v) for v in runs])),
        "seconds_per_run": seconds / max(len(runs), 1),
    } | (
        {
            "learned_stop_at": stops,
            "best_at_learned_stop": [
                float(np.min(v[:n])) if n else None for v, n in zip(runs, stops, strict=True)
            ],
        }
        if stops is not None
        else {}
    )


def single_objective(args):
    out = {}
    for name in args.single:
        p = problems.get(name)
        budget = int(np.ceil(args.budget_factor * JONES_1998[name]))
        row = {
            "dim": p.dim,
            "budget": budget,
            "optimum": p.optimum,
            "jones_1998": JONES_1998[name],
            "transform": "log" if name in TRANSFORMS else None,
        }
        t = time.perf_counter()
        out_runs = [
            run_ego_single(p, budget, s, args.batch_size, args.population, args.generations)
            for s in range(args.seeds)
        ]
        row["ego"] = _summary(
            [r[0] for r in out_runs], p.optimum, time.perf_counter() - t, [r[1] for r in out_runs]
        )
        if f"smt-{name}" not in args.skip and "smt" not in args.skip:
            t = time.perf_counter()
            runs = [run_smt_single(p, budget, s) for s in range(args.smt_seeds)]
            row["smt_ego"] = _summary(runs, p.optimum, time.perf_counter() - t)
        t = time.perf_counter()
        runs = [run_random_single(p, budget, s) for s in range(args.seeds)]
        row["random"] = _summary(runs, p.optimum, time.perf_counter() - t)
        out[name] = row
        print(f"# {name}: {json.dumps(row)}", file=sys.stderr)
    return out


def run_ego_pareto(p, budget, seed, n_initial, batch_size, population, generations, infill):
    ego = EGO(
        p.space,
        n_objectives=2,
        batch_size=batch_size,
        seed=seed,
        n_initial=n_initial,
        population=population,
        generations=generations,
        infill=infill,
    )
    X = ego.initial_design()
    ego.tell(X, p(X))
    while ego.X.shape[0] < budget:
        X = ego.ask(n=min(batch_size, budget - ego.X.shape[0]))
        ego.tell(X, p(X))
    return ego.Y


def run_qlognehvi(p, budget, seed, n_initial, batch_size):
    """BoTorch's qLogNEHVI (Daulton et al. 2021; Ament et al. 2023) as its tutorials set it up.

    Independent GPs per objective (SingleTaskGP, inputs normalized, outputs
    standardized), a scrambled Sobol initial design, batches optimized
    sequentially by multi-start L-BFGS-B, the benchmark's reference point.
    """
    import torch
    from botorch.acquisition.multi_objective.logei import (
        qLogNoisyExpectedHypervolumeImprovement,
    )
    from botorch.fit import fit_gpytorch_mll
    from botorch.models import ModelListGP, SingleTaskGP
    from botorch.models.transforms import Normalize, Standardize
    from botorch.optim import optimize_acqf
    from botorch.sampling import SobolQMCNormalSampler
    from botorch.utils.sampling import draw_sobol_samples
    from gpytorch.mlls import SumMarginalLogLikelihood

    torch.manual_seed(seed)
    torch.set_num_threads(1)  # as EGO's one BLAS thread: a fair and repeatable comparison
    bounds = torch.tensor(np.array([p.lower, p.upper]), dtype=torch.double)
    X = draw_sobol_samples(bounds, n=n_initial, q=1, seed=seed).squeeze(1)
    Y = -torch.tensor(p(X.numpy()))
    while X.shape[0] < budget:
        models = [
            SingleTaskGP(
                X, Y[:, i : i + 1], input_transform=Normalize(p.dim),
                outcome_transform=Standardize(1),
            )
            for i in range(2)
        ]
        model = ModelListGP(*models)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            fit_gpytorch_mll(SumMarginalLogLikelihood(model.likelihood, model))
            acq = qLogNoisyExpectedHypervolumeImprovement(
                model=model,
                ref_point=(-REFERENCE).tolist(),
                X_baseline=X,
                prune_baseline=True,
                sampler=SobolQMCNormalSampler(torch.Size([128])),
            )
            q = min(batch_size, budget - X.shape[0])
            new, _ = optimize_acqf(
                acq, bounds=bounds, q=q, num_restarts=10, raw_samples=512,
                options={"batch_limit": 5, "maxiter": 200}, sequential=True,
            )
        X = torch.cat([X, new])
        Y = torch.cat([Y, -torch.tensor(p(new.numpy()))])
    return -Y.numpy()


def run_nsga2(p, budget, seed, pop_size):
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    class Wrapped(Problem):
        def __init__(self):
            super().__init__(n_var=p.dim, n_obj=2, xl=np.array(p.lower), xu=np.array(p.upper))
            self.seen = []

        def _evaluate(self, x, out, *a, **k):
            out["F"] = p(x)
            self.seen.append(out["F"])

    prob = Wrapped()
    minimize(prob, NSGA2(pop_size=pop_size), ("n_evals", budget), seed=seed, verbose=False)
    return np.vstack(prob.seen)[:budget]


def run_random(p, budget, seed):
    return p(p.space.from_unit(np.random.default_rng(seed).random((budget, p.dim))))


def true_front(p, points=4001):
    """The true front: the non-dominated part of g = 1 (x2..xd = 0)."""
    x1 = np.linspace(0.0, 1.0, points)
    F = p(np.column_stack([x1, np.zeros((points, p.dim - 1))]))
    return F[non_dominated(F)]


def coverage(Y, front):
    """Share of the true front's f1 range that the non-dominated set of ``Y`` spans."""
    F = Y[non_dominated(Y)]
    lo, hi = front[:, 0].min(), front[:, 0].max()
    f1 = np.clip(F[:, 0], lo, hi)
    return float((f1.max() - f1.min()) / (hi - lo)) if F.shape[0] else 0.0


def two_objective(args):
    out = {}
    botorch = "botorch" not in args.skip and importlib.util.find_spec("botorch") is not None
    budget, n0, q = args.zdt_budget, args.zdt_initial, args.zdt_batch
    for name in args.multi:
        p = problems.get(name, dim=args.zdt_dim)
        front = true_front(p)
        row = {
            "dim": p.dim,
            "budget": args.zdt_budget,
            "max_hv": hypervolume(front, REFERENCE),
        }
        methods = [
            (
                label,
                args.seeds,
                lambda s, p=p, infill=infill: run_ego_pareto(
                    p, budget, s, n0, q, args.population, args.generations, infill
                ),
            )
            for label, infill in (("ego", "ehvi"), ("ego_pareto_weif", "pareto-weif"))
        ]
        methods += [
            ("nsga2", args.seeds, lambda s, p=p: run_nsga2(p, budget, s, args.nsga2_pop)),
            (
                "nsga2_10x",
                args.seeds,
                lambda s, p=p: run_nsga2(p, 10 * budget, s, 5 * args.nsga2_pop),
            ),
            (
                "random",
                args.seeds,
                lambda s, p=p: run_random(p, budget, s),
            ),
        ]
        if botorch:
            methods.append(
                (
                    "qlognehvi",
                    args.botorch_seeds,
                    lambda s, p=p: run_qlognehvi(p, budget, s, n0, q),
                )
            )
        for label, seeds, fn in methods:
            if args.multi_methods and label not in args.multi_methods:
                continue
            t = time.perf_counter()
            Ys = [fn(s) for s in range(seeds)]
            hvs = [hypervolume(Y, REFERENCE) for Y in Ys]
            cover = [coverage(Y, front) for Y in Ys]
            row[label] = {
                "hv": hvs,
                "median_hv": float(np.median(hvs)),
                "worst_hv": float(np.min(hvs)),
                "f1_coverage": cover,
                "median_f1_coverage": float(np.median(cover)),
                "worst_f1_coverage": float(np.min(cover)),
                "seconds_per_run": (time.perf_counter() - t) / max(seeds, 1),
            }
        out[name] = row
        print(f"# {name}: {json.dumps(row)}", file=sys.stderr)
    return out


def stopping(args):
    """Branin as the service runs it with two workers: where each rule stops, what it found."""
    p = problems.get("branin")
    out = {"problem": "branin", "initial": 10, "batch": 2, "budget": 30}
    for rule in ("learned", "paper"):
        used, best, hit = [], [], []
        for seed in range(args.seeds):
            ego = EGO(p.space, batch_size=2, seed=seed, n_initial=10, stopping=rule,
                      population=args.population, generations=args.generations)
            X = ego.initial_design()
            ego.tell(X, p(X))
            while ego.X.shape[0] < 30 and not ego.converged:
                X = ego.ask(n=min(2, 30 - ego.X.shape[0]))
                ego.tell(X, p(X))
            used.append(int(ego.X.shape[0]))
            best.append(float(np.min(ego.Y)))
            hit.append(_reached(ego.Y[:, 0], p.optimum))
        out[rule] = {
            "evaluations": used,
            "best": best,
            "evals_to_1pct": hit,
            "reached": f"{sum(h is not None for h in hit)}/{len(hit)}",
        }
    print(f"# stopping: {json.dumps(out)}", file=sys.stderr)
    return out


def overhead(args):
    d, n, q = 16, args.overhead_n, 8
    space = DesignSpace(names=[f"x{i}" for i in range(d)], lower=[0.0] * d, upper=[1.0] * d)
    rng = np.random.default_rng(0)
    X = rng.random((n + 3 * q, d))
    # a smooth anisotropic test response (a 16-variable sum of shifted quadratics and sines)
    Y = np.sum(np.arange(1, d + 1) * (X - 0.3) ** 2, axis=1) + np.sin(6 * X[:, 0]) * X[:, 1]
    ego = EGO(space, batch_size=q, seed=0, n_initial=200)
    ego.tell(X[:n], Y[:n])
    t = time.perf_counter()
    ego.ask()
    restart = time.perf_counter() - t
    warm, cpu = [], []
    for k in range(3):
        ego.tell(X[n + k * q : n + (k + 1) * q], Y[n + k * q : n + (k + 1) * q])
        t, c = time.perf_counter(), time.process_time()
        ego.ask()
        warm.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    # the service's pattern: a new EGO told every stored evaluation, then asked
    rebuilt = EGO(space, batch_size=q, seed=0, n_initial=200)
    t = time.perf_counter()
    rebuilt.tell(ego.X, ego.Y)
    rebuilt.ask()
    rebuild = time.perf_counter() - t
    t = time.perf_counter()
    ego.trust()
    trust_s = time.perf_counter() - t
    return {
        "n": n,
        "d": d,
        "batch": q,
        "seconds_trust_report": trust_s,
        "seconds_rebuild_and_ask_same_process": rebuild,
        "seconds_fit_and_ask": warm,
        "median_seconds_fit_and_ask": float(np.median(warm)),
        "cpu_seconds_fit_and_ask": cpu,
        "median_cpu_seconds_fit_and_ask": float(np.median(cpu)),
        "seconds_first_ask_after_restart": restart,
    }


def ask_speed(args):
    """CPU seconds of a two-objective (EHVI) ask of q designs at n told, the service's way.

    A serial run of ZDT1 to ``n + 8`` evaluations provides the data and warms the
    hyperparameter chain as the service's process has it warm; each timed ask is
    a new EGO told the first ``n - k`` evaluations (k = 0, 1, 2: three states)
    with the next 4 designs pending, so no memoized answer is reused.
    """
    p = problems.get("zdt1", dim=args.zdt_dim)
    n = args.ask_n
    ego = EGO(p.space, n_objectives=2, batch_size=4, seed=0, n_initial=args.zdt_initial,
              population=args.population, generations=args.generations)
    X = ego.initial_design()
    ego.tell(X, p(X))
    while ego.X.shape[0] < n + 8:
        X = ego.ask()
        ego.tell(X, p(X))
    X, Y = ego.X, ego.Y
    out = {"problem": "zdt1", "d": p.dim, "n": n, "pending": 4, "asks": {}}
    for q in args.ask_sizes:
        cpu, wall = [], []
        for k in range(3):
            e = EGO(p.space, n_objectives=2, batch_size=4, seed=0, n_initial=args.zdt_initial,
                    population=args.population, generations=args.generations)
            e.tell(X[: n - k], Y[: n - k])
            t, c = time.perf_counter(), time.process_time()
            e.ask(n=q, pending=X[n - k : n - k + 4])
            cpu.append(time.process_time() - c)
            wall.append(time.perf_counter() - t)
        out["asks"][str(q)] = {
            "cpu_seconds": cpu,
            "median_cpu_seconds": float(np.median(cpu)),
            "median_cpu_ms_per_design": 1e3 * float(np.median(cpu)) / q,
            "median_wall_seconds": float(np.median(wall)),
        }
    print(f"# ask speed: {json.dumps(out)}", file=sys.stderr)
    return out


def _fmt(x, digits=1):
    if x is None:
        return "-"
    return f"{x:.{digits}f}" if isinstance(x, float) else str(x)


def _seeds(r):
    return f" ({len(r['hv'])} seeds)" if r else ""


def _hv(r, worst=False):
    if not r:
        return "not run"
    return f"{r['median_hv']:.3f}" + (f" / {r['worst_hv']:.3f}" if worst else "")


def _learned(e):
    stops = [n for n in e["learned_stop_at"] if n is not None]
    if not stops:
        return "did not stop"
    best = [b for b in e["best_at_learned_stop"] if b is not None]
    n = len(e["learned_stop_at"])
    return f"{np.median(stops):.0f} ({len(stops)}/{n}), {np.median(best):.4f}"


def markdown(result):
    lines = []
    if result.get("single"):
        lines += [
            "| problem | d | budget | Jones 1998 | EGO evals to 1 % (reached) | EGO best "
            "| EGO learned stop (median evals, best there) "
            "| SMT EGO evals (reached) | SMT best | random evals (reached) | random best "
            "| EGO s/run | SMT s/run |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for name, r in result["single"].items():
            e, s, rnd = r["ego"], r.get("smt_ego"), r["random"]
            lines.append(
                f"| {name}{' (log f)' if r['transform'] else ''} | {r['dim']} | {r['budget']} "
                f"| {r['jones_1998']} "
                f"| {_fmt(e['median_evals_to_1pct'])} ({e['reached']}) | {e['median_best']:.4f} "
                f"| {_learned(e)} "
                + (
                    f"| {_fmt(s['median_evals_to_1pct'])} ({s['reached']}) "
                    f"| {s['median_best']:.4f} "
                    if s
                    else "| not run | - "
                )
                + f"| {_fmt(rnd['median_evals_to_1pct'])} ({rnd['reached']}) "
                f"| {rnd['median_best']:.4f} | {e['seconds_per_run']:.1f} "
                f"| {_fmt(s['seconds_per_run']) if s else '-'} |"
            )
        lines.append("")
    if result.get("multi"):
        lines += [
            "| problem | d | evals | max HV | EGO (EHVI) HV median / worst | f1 covered median "
            "/ worst | EGO (paper's WEIFs) HV | NSGA-II HV | random HV | NSGA-II HV at 10x evals "
            "| qLogNEHVI HV median / worst (seeds) | EGO s/run | qLogNEHVI s/run |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for name, r in result["multi"].items():
            e, b = r.get("ego"), r.get("qlognehvi")
            lines.append(
                f"| {name} | {r['dim']} | {r['budget']} | {r['max_hv']:.3f} "
                f"| {_hv(e, worst=True)} "
                + (
                    f"| {e['median_f1_coverage']:.2f} / {e['worst_f1_coverage']:.2f} "
                    if e
                    else "| - "
                )
                + f"| {_hv(r.get('ego_pareto_weif'))} | {_hv(r.get('nsga2'))} "
                f"| {_hv(r.get('random'))} | {_hv(r.get('nsga2_10x'))} "
                f"| {_hv(b, worst=True)}{_seeds(b)} "
                f"| {_fmt(e['seconds_per_run']) if e else '-'} "
                f"| {_fmt(b['seconds_per_run']) if b else '-'} |"
            )
        lines.append("")
    if result.get("stopping"):
        st = result["stopping"]
        lines += [
            f"| Branin, {st['initial']} initial, batches of {st['batch']}, budget {st['budget']} "
            "| evaluations used (median, range) | reached 1 % | median best |",
            "|---|---|---|---|",
        ]
        for rule in ("learned", "paper"):
            r = st[rule]
            lines.append(
                f"| stopping = {rule} | {np.median(r['evaluations']):.0f} "
                f"({min(r['evaluations'])}-{max(r['evaluations'])}) | {r['reached']} "
                f"| {np.median(r['best']):.4f} |"
            )
        lines.append("")
    if result.get("overhead"):
        o = result["overhead"]
        lines += [
            "| overhead | n | d | batch | fit + ask (median s; CPU s) | new EGO told all + ask (s) "
            "| first ask in a new process (s) | trust report (s) |",
            "|---|---|---|---|---|---|---|---|",
            f"| EGO | {o['n']} | {o['d']} | {o['batch']} | {o['median_seconds_fit_and_ask']:.2f}; "
            f"{o['median_cpu_seconds_fit_and_ask']:.2f} "
            f"| {o['seconds_rebuild_and_ask_same_process']:.2f} "
            f"| {o['seconds_first_ask_after_restart']:.2f} | {o['seconds_trust_report']:.2f} |",
            "",
        ]
    if result.get("ask_speed"):
        a = result["ask_speed"]
        lines += [
            f"| EHVI ask, {a['problem']}, d = {a['d']}, n = {a['n']}, {a['pending']} pending "
            "| CPU s (median of 3) | CPU ms per design | wall s |",
            "|---|---|---|---|",
        ] + [
            f"| {q} designs | {r['median_cpu_seconds']:.2f} | {r['median_cpu_ms_per_design']:.0f} "
            f"| {r['median_wall_seconds']:.2f} |"
            for q, r in a["asks"].items()
        ]
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10, help="seeds for EGO, NSGA-II, random")
    ap.add_argument("--botorch-seeds", type=int, default=10, help="seeds for qLogNEHVI (slow)")
    ap.add_argument("--smt-seeds", type=int, default=1, help="seeds for SMT's (slow) EGO")
    ap.add_argument(
        "--budget-factor",
        type=float,
        default=1.5,
        help="single-objective budget = factor x Jones et al.'s count",
    )
    ap.add_argument("--batch-size", type=int, default=1, help="EGO batch (Jones: sequential)")
    ap.add_argument("--population", type=int, default=64)
    ap.add_argument("--generations", type=int, default=40)
    ap.add_argument("--single", nargs="*", default=list(SINGLE))
    ap.add_argument("--multi", nargs="*", default=list(MULTI))
    ap.add_argument(
        "--multi-methods", nargs="*", default=None,
        help="two-objective methods to run (default all): ego, ego_pareto_weif, nsga2, "
        "nsga2_10x, random, qlognehvi",
    )
    ap.add_argument("--zdt-dim", type=int, default=6)
    ap.add_argument("--zdt-budget", type=int, default=100)
    ap.add_argument("--zdt-initial", type=int, default=20)
    ap.add_argument("--zdt-batch", type=int, default=4)
    ap.add_argument("--nsga2-pop", type=int, default=20)
    ap.add_argument("--overhead-n", type=int, default=500)
    ap.add_argument("--ask-n", type=int, default=100, help="told designs of the ask-speed part")
    ap.add_argument("--ask-sizes", type=int, nargs="*", default=[8, 16, 24])
    ap.add_argument(
        "--skip",
        nargs="*",
        default=["smt-hartmann6"],
        help="parts to skip: single, multi, stopping, overhead, ask, smt, smt-<problem>, "
        "botorch",
    )
    args = ap.parse_args(argv)
    result = {"args": vars(args)}
    if "single" not in args.skip:
        result["single"] = single_objective(args)
    if "multi" not in args.skip:
        result["multi"] = two_objective(args)
    if "stopping" not in args.skip:
        result["stopping"] = stopping(args)
    if "overhead" not in args.skip:
        result["overhead"] = overhead(args)
    if "ask" not in args.skip:
        result["ask_speed"] = ask_speed(args)
    print(markdown(result))
    print()
    print(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
