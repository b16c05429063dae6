"""The free-vortex wake beside Peters-He (``python -m benchmarks.free_wake``), JSON on stdout.

On one core: the baseline trimmed with the free wake (a cold wake start)
and with Peters-He in the same run (wall time, wake updates, revolutions,
J_V, the 4/rev hub loads, the retreating-side stall block), the wake's share
of the free-wake time (cProfile, cumulative time in the wake update), the
first call of the wake kernels in a process (compilation or the numba
cache), the inflow of the two trims (disk mean beside Glauert's momentum
value, the first-harmonic gradients k_x, k_y of lambda_i = lambda_0 (1 +
k_x r cos psi + k_y r sin psi), c_x = lambda_0 k_x), the free wake's
time-averaged inflow over the disk (the actuator disk's quantity, without
the blade's own trailers), Peters-He under the free-wake baseline's own
loading (15 and 108 states), and random in-bound designs with the free
wake (each started from the baseline's wake and trim): median wall time,
how many converged and why not. Goal of the issue: a random design <= 1.5
s median and <= 3x Peters-He. ``--validation`` adds the wake's reference
cases (:mod:`simulator.inflow.free_wake.validation`; the default
[free_wake] options, 4 blades of the paper's chord, C_T = 0.005): hover
with 3 free and 4 far turns (kappa, the tip vortex against Landgrebe over
the first turn), forward flight at mu = 0.35, alpha_s = 6 deg, 2 turns
(disk mean against Glauert, k_x against tan(chi/2) and Pitt-Peters).
"""

import argparse
import cProfile
import json
import math
import os
import pstats
import statistics
import time

import numpy as np


def _inflow_fit(details) -> dict:
    """Disk mean of lambda_i (weights r dr) and its first-harmonic gradients, blade 1."""
    setup = details.setup
    lam = details.trim.revolution.field("lam_i")[:, 0, :]
    psi = details.trim.revolution.psi
    r, w = setup.r_a, setup.dr_a * setup.r_a
    rr, pp = np.meshgrid(r, psi)
    ww = np.broadcast_to(w, lam.shape).ravel()
    basis = np.stack([np.ones(rr.size), (rr * np.cos(pp)).ravel(), (rr * np.sin(pp)).ravel()], 1)
    coef = np.linalg.lstsq(basis * np.sqrt(ww)[:, None], lam.ravel() * np.sqrt(ww),
                           rcond=None)[0]
    mean = float(np.sum(lam * w[None, :]) / (lam.shape[0] * w.sum()))
    return {"mean": mean, "k_x": float(coef[1] / mean), "k_y": float(coef[2] / mean),
            "c_x": float(coef[1]), "c_y": float(coef[2])}


def _case(evaluate_detailed, config, design=None, keep=None):
    t0, c0 = time.perf_counter(), time.process_time()
    result, details = evaluate_detailed(design, config)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    if keep is not None:
        keep.append(details)
    out = {"wall_s": wall, "cpu_s": cpu, "converged": result.converged, "reason": result.reason,
           "revolutions": result.trim["revolutions"] if result.trim else None}
    if result.objectives is not None:
        out.update(J_V=result.objectives["vibration"], power=result.objectives["power"],
                   hub_loads_nbrev=result.hub_loads_nbrev, stall=result.stall,
                   inflow=_inflow_fit(details), CT=result.rotor["CT"],
                   inflow_outboard_at_200_deg_m_s=_outboard_inflow(details),
                   alpha_shaft_deg=result.trim["alpha_shaft"])
    if result.inflow and "wake" in result.inflow:
        out["wake"] = result.inflow["wake"]
    return out


def preceding_vortices(details, config, psi_deg=(190, 200, 210, 220, 240, 270, 300, 330)
                       ) -> dict:
    """What the other blades' tip vortices induce at blade 1's outboard stations (m/s, down +).

    At the converged wake: only the tip-vortex segments of blades 2-4 (their
    far wake included), at blade 1's stations r/R >= 0.8; with the distance
    of the nearest marker of each other blade from blade 1's tip at 200 deg.
    """
    from simulator.inflow.free_wake.biot_savart import wake_velocity
    from simulator.inflow.free_wake.geometry import vortex_system
    from simulator.inflow.free_wake.rotor_wake import wake_grid

    setup, wake = details.setup, details.wake.wake
    grid = wake_grid(config, setup.r_a, setup.dr_a)
    a, b, g, rc = vortex_system(grid, wake.load, wake.table, wake.tip)
    tip_segments = wake.tip.shape[1] - 1 + grid.n_far
    g = g.copy()
    g[:, :-tip_segments] = 0.0
    n = grid.n_psi
    psi = np.arange(n) * grid.step
    pts = np.stack([grid.r[None, :] * np.cos(psi)[:, None], grid.r[None, :] * np.sin(psi)[:, None],
                    wake.load.z], axis=-1).reshape(-1, 3)
    vel = np.zeros((pts.shape[0], 3))
    wake_velocity(pts, np.repeat(np.arange(n), grid.r.size), a, b, g, rc,
                  np.ascontiguousarray(grid.offsets[1:]), vel)
    down = -vel[:, 2].reshape(n, -1) * setup.omega * setup.radius
    outboard = grid.r >= 0.8
    out = {"r_over_R": grid.r[outboard].round(4).tolist(), "induced_m_s": {
        str(p): down[round(p / 360 * n) % n, outboard].round(2).tolist() for p in psi_deg}}
    j = round(200 / 360 * n) % n
    tip = np.array([math.cos(psi[j]), math.sin(psi[j]), wake.load.z[j, -1]])
    nearest = []
    for k in range(1, grid.n_blades):
        markers = wake.tip[(j + grid.offsets[k]) % n]
        d = np.linalg.norm(markers - tip, axis=1)
        i = int(np.argmin(d))
        nearest.append({"blade": k + 1, "distance_R": float(d[i]),
                        "below_R": float(tip[2] - markers[i, 2])})
    out["nearest_marker_to_the_tip_at_200_deg"] = nearest
    return out


def _disk(details, config) -> dict:
    """The converged wake's time-averaged inflow over the disk (``validation.disk_inflow``).

    Beside it the rigid vortex lattice of the same loading, every trailer and shed
    segment over two turns without roll-up (``validation.lattice_disk_inflow``).
    """
    from simulator.inflow.free_wake.rotor_wake import wake_grid
    from simulator.inflow.free_wake.validation import disk_inflow, lattice_disk_inflow

    setup, wake = details.setup, details.wake.wake
    grid = wake_grid(config, setup.r_a, setup.dr_a)
    out = {}
    for name, d in (("free_wake", disk_inflow(grid, wake.load, wake.table, wake.tip)),
                    ("rigid_lattice", lattice_disk_inflow(grid, wake.load, wake.table))):
        out[name] = {"mean": d["mean"], "k_x": d["k_x"], "k_y": d["k_y"],
                     "c_x": d["k_x"] * d["mean"], "c_y": d["k_y"] * d["mean"]}
    return out


def _peters_he_under(details, config) -> dict:
    """Peters-He (15 and 108 states) under the free-wake baseline's own periodic loading.

    The two inflow models compared under the same blade loading (their
    trims load the blades differently): mean, k_x, k_y of blade 1's
    lambda_i as :func:`_inflow_fit` (weights r dr).
    """
    from simulator.inflow.free_wake.rotor_wake import wake_grid
    from simulator.inflow.free_wake.validation import first_harmonic, peters_he_inflow

    setup, trim, load = details.setup, details.trim, details.wake.wake.load
    lift = trim.revolution.sections.lift / (setup.rho * (setup.omega * setup.radius)**2
                                             * setup.radius)
    grid = wake_grid(config, setup.r_a, setup.dr_a)
    CT = float(lift[:, 0, :].sum(axis=0) @ setup.dr_a) * grid.n_blades / (math.pi * lift.shape[0])
    out = {}
    for M, P in ((4, 5), (10, 15)):
        lam = peters_he_inflow(lift, setup.r_a, setup.dr_a, load.mu_x, load.lambda_free, CT,
                               grid.n_psi, M, P)
        fit = first_harmonic(grid, lam)
        out[f"M{M}_P{P}"] = {"mean": fit["mean"], "k_x": fit["k_x"], "k_y": fit["k_y"],
                             "c_x": fit["k_x"] * fit["mean"], "c_y": fit["k_y"] * fit["mean"]}
    return out


def _outboard_inflow(details, psi_deg=200) -> list:
    """Blade 1's induced inflow (m/s) at r/R >= 0.8 at ``psi_deg``."""
    setup = details.setup
    lam = details.trim.revolution.field("lam_i")[:, 0, :]
    j = round(psi_deg / 360 * lam.shape[0]) % lam.shape[0]
    return (lam[j, setup.r_a >= 0.8] * setup.omega * setup.radius).round(2).tolist()


def validation() -> dict:
    """The uniform-loading reference cases of the wake (module docstring)."""
    from simulator.config import Config
    from simulator.inflow import momentum_inflow
    from simulator.inflow.free_wake.geometry import Loading
    from simulator.inflow.free_wake.rotor_wake import wake_grid
    from simulator.inflow.free_wake.validation import (
        disk_inflow,
        first_harmonic,
        gauss_stations,
        landgrebe_tip_vortex,
        uniform_wake,
    )

    CT = 0.005
    r, edges = gauss_stations()
    out = {}
    for name, turns, far, mu, alpha, sweeps in (("hover", 3.0, 4.0, 0.0, 0.0, 40),
                                                ("forward_mu_0.35", 2.0, 0.0, 0.35, 6.0, 24)):
        config = Config.model_validate({"free_wake": {"turns": turns, "far_wake_turns": far}})
        grid = wake_grid(config, r, np.diff(edges))
        mu_x, lam_free = mu * math.cos(math.radians(alpha)), mu * math.sin(math.radians(alpha))
        t0 = time.perf_counter()
        wake = uniform_wake(grid, CT, mu_x, lam_free, sweeps)
        case = {"sweeps": sweeps, "seconds": time.perf_counter() - t0,
                "last_change_R": wake["change"], "kappa": wake["kappa"]}
        fit = first_harmonic(grid, wake["inflow"])
        lam_i, lam = momentum_inflow(CT, mu_x, lam_free)
        case.update(mean_inflow=fit["mean"], glauert=lam_i, mean_over_glauert=fit["mean"] / lam_i,
                    k_x=fit["k_x"], k_y=fit["k_y"])
        if mu > 0.0:
            shape = (grid.n_psi, r.size)
            load = Loading(np.full(shape, wake["gamma"]), np.zeros(shape), mu_x, lam_free)
            disk = disk_inflow(grid, load, np.full(shape, lam_i), wake["tip"])
            case["disk"] = {"mean": disk["mean"], "mean_over_glauert": disk["mean"] / lam_i,
                            "k_x": disk["k_x"], "k_y": disk["k_y"]}
        if mu > 0.0:
            chi = math.atan2(mu_x, lam)
            case.update(tan_half_chi=math.tan(0.5 * chi),
                        pitt_peters_k_x=15.0 * math.pi / 32.0 * math.tan(0.5 * chi))
        else:
            tip, ages = wake["tip"], wake["ages"]
            radius, z = landgrebe_tip_vortex(ages, CT, config.rotor.solidity, 0.0, 4)
            first = ages <= 2.0 * math.pi
            got_r = np.hypot(tip[:, :, 0], tip[:, :, 1]).mean(axis=0)
            got_z = tip[:, :, 2].mean(axis=0)
            case.update(
                landgrebe_radius_error_max_R=float(np.abs(got_r - radius)[first].max()),
                landgrebe_descent_error_max_R=float(np.abs(got_z - z)[first].max()),
                at_one_turn={"r": float(got_r[first][-1]), "r_landgrebe": float(radius[first][-1]),
                             "z": float(got_z[first][-1]), "z_landgrebe": float(z[first][-1])})
        out[name] = case
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=5)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--validation", action="store_true",
                        help="also run the wake's uniform-loading reference cases")
    args = parser.parse_args(argv)
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    from simulator.config import config_from_dict
    from simulator.design import STRUCTURAL_VARIABLES
    from simulator.evaluate import _compile_kernels, baseline_start, evaluate_detailed
    from simulator.inflow import momentum_inflow
    from simulator.inflow.free_wake import geometry

    numerics = {"time_limit_s": args.time_limit}
    free = config_from_dict({"models": {"inflow": "free-wake"}, "numerics": numerics})
    peters = config_from_dict({"models": {"inflow": "peters-he"}, "numerics": numerics})
    compile_s = _compile_kernels(free)
    t0 = time.perf_counter()
    from simulator.inflow.free_wake.biot_savart import wake_velocity
    wake_velocity(np.zeros((1, 3)), np.zeros(1, dtype=np.int64), np.zeros((1, 1, 3)),
                  np.zeros((1, 1, 3)), np.zeros((1, 1)), np.zeros((1, 1)),
                  np.zeros(1, dtype=np.int64), np.zeros((1, 3)))
    first_wake_call = time.perf_counter() - t0
    assert geometry.wake_velocity is wake_velocity
    out = {"march_compile_s": compile_s, "wake_kernel_first_call_s": first_wake_call}
    prof = cProfile.Profile()
    prof.enable()
    kept = []
    out["free_wake_baseline"] = _case(evaluate_detailed, free, keep=kept)
    prof.disable()
    if kept[0].wake is not None and kept[0].wake.wake is not None:
        out["free_wake_baseline"]["preceding_tip_vortices"] = preceding_vortices(kept[0], free)
        out["free_wake_baseline"]["disk_inflow"] = _disk(kept[0], free)
        out["free_wake_baseline"]["peters_he_under_this_loading"] = _peters_he_under(kept[0], free)
    stats = pstats.Stats(prof)
    cumulative = {f"{k[0].rsplit('/', 1)[-1]}:{k[2]}": v[3] for k, v in stats.stats.items()}
    wake_s = cumulative.get("rotor_wake.py:update", 0.0)
    out["free_wake_baseline"]["wake_update_s"] = wake_s
    out["free_wake_baseline"]["wake_share"] = wake_s / out["free_wake_baseline"]["wall_s"]
    out["peters_he_baseline"] = _case(evaluate_detailed, peters)
    for case in ("free_wake_baseline", "peters_he_baseline"):
        c = out[case]
        if "CT" in c:
            a = math.radians(c["alpha_shaft_deg"])
            mu = free.flight.mu
            c["inflow"]["glauert"] = momentum_inflow(c["CT"], mu * math.cos(a),
                                                     mu * math.sin(a))[0]
            lam_total = momentum_inflow(c["CT"], mu * math.cos(a), mu * math.sin(a))[1]
            chi = math.atan2(mu * math.cos(a), lam_total)
            c["inflow"]["tan_half_chi"] = math.tan(0.5 * chi)
            c["inflow"]["pitt_peters_k_x"] = 15.0 * math.pi / 32.0 * math.tan(0.5 * chi)
    baseline_start(free)
    baseline_start(peters)
    rng = np.random.default_rng(args.seed)
    random_fw, random_ph = [], []
    for _ in range(args.designs):
        design = {v.name: float(rng.uniform(v.lower, v.upper)) for v in STRUCTURAL_VARIABLES}
        random_fw.append(_case(evaluate_detailed, free, design))
        random_ph.append(_case(evaluate_detailed, peters, design))
    out["random_designs"] = args.designs
    if random_fw:
        out["random_free_wake_median_s"] = statistics.median(c["wall_s"] for c in random_fw)
        out["random_peters_he_median_s"] = statistics.median(c["wall_s"] for c in random_ph)
        out["random_free_wake_median_cpu_s"] = statistics.median(c["cpu_s"] for c in random_fw)
        out["random_peters_he_median_cpu_s"] = statistics.median(c["cpu_s"] for c in random_ph)
    out["random_free_wake_converged"] = sum(c["converged"] for c in random_fw)
    out["random_peters_he_converged"] = sum(c["converged"] for c in random_ph)
    out["random_free_wake_not_converged"] = [c["reason"] for c in random_fw if not c["converged"]]
    out["random_free_wake_updates"] = [c.get("wake", {}).get("updates") for c in random_fw]
    if args.validation:
        out["validation"] = validation()
    out["goal_s"] = {"random_free_wake_median": 1.5, "ratio_to_peters_he": 3.0}
    out["load_average_1_5_15"] = os.getloadavg()
    print(json.dumps(out, indent=2, default=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
