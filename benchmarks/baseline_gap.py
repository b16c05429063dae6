"""Why the box designs start below the baseline: a blend study of their properties.

Run: ``python -m benchmarks.baseline_gap``.

The baseline blade is its own BO-105-like property set
(:mod:`simulator.structure.baseline`); the design next to it in the design
space, all walls 4 mm, is the box section of the paper's Fig. 2
(:mod:`simulator.structure.section`). This script evaluates blades whose
spanwise properties move from the baseline's to the 4 mm box design's,

    p(s) = (1 - s) p_baseline + s p_box,

one group of properties at a time (the rest kept at the baseline's) and all
together, at the paper's case (``simulator.evaluate``, default models:
Peters-He inflow, mu = 0.35), and the box design with one group kept at the
baseline's (``all but ...``), and prints JSON: for each blend J_V, J_P, the
six 4/rev hub loads, the 3, 4 and 5/rev tip twist and flap deflection, the
retained frequencies and the distance of the 2nd
flap and the 1st torsion mode from 3, 4 and 5/rev.

Both blades share the hub, the root fitting (its extent and stiffness
factor) and the mesh, so every blend is a blade of the same intervals. The
blended blade enters the evaluation in place of the blade of the design
vector (the baseline's m_ns and pretwist): the property builder is replaced
in the modules that call it, for the blended design only.

``--calibration`` evaluates instead the calibration changes of
docs/structure.md: the baseline's section with its elastic axis, torsion
stiffness and inertia, or centre of mass changed, and the design section
with the fixed parts' shear centre moved.
"""

import argparse
import importlib
import json
import os
import time
from contextlib import contextmanager
from dataclasses import replace

import numpy as np

GROUPS = {
    "flap stiffness": ("EI_flap",),
    "lag stiffness": ("EI_lag",),
    "torsion stiffness": ("GJ",),
    "axial stiffness": ("EA",),
    "mass and inertia": ("mass", "polar_inertia", "mass_inertia_flap", "mass_inertia_lag"),
    "centre of mass offset": ("cg_offset",),
    "elastic axis offset": ("ac_offset",),
    "stress points": ("fibre_x", "fibre_z", "torsion_shear_per_twist_rate"),
}
# a design vector that differs from the baseline's only by a negligible m_ns, so that
# the evaluation treats it as a design started from the baseline's trim
MARK = 1e-12


def blended_properties(config, fraction: dict[str, float]):
    """BladeProperties with each property ``name`` blended by ``fraction.get(name, 0)``
    from the baseline blade (0) to the 4 mm box design (1)."""
    from simulator.design import baseline_design
    from simulator.structure.blade import _baseline_rows, _section_rows, _spanwise

    design = baseline_design()
    edges, base = _baseline_rows(config, design)
    edges_box, box = _section_rows(config, design)
    assert edges == edges_box
    rows = []
    for (a, b, vb), (_, _, vx) in zip(base, box, strict=True):
        row = {k: (1.0 - fraction.get(k, 0.0)) * np.asarray(vb[k])
               + fraction.get(k, 0.0) * np.asarray(vx[k]) for k in vb}
        rows.append((a, b, row))
    return _spanwise(config, design, edges, rows)


@contextmanager
def blade_of_mark(props):
    """Evaluate ``props`` for the design with m_ns = MARK (every other design unchanged)."""
    # the modules, not the names that the package exports (``simulator.evaluate`` is a function)
    modules = [importlib.import_module(f"simulator.{m}")
               for m in ("structure.modes", "constraints", "evaluate")]
    original = modules[0].blade_properties

    def patched(config, design):
        return props if design.get("mns") == MARK else original(config, design)

    for m in modules:
        m.blade_properties = patched
    modules[2]._STABILITY.clear()  # cached per design vector: the mark is reused
    try:
        yield
    finally:
        for m in modules:
            m.blade_properties = original


def _tip_harmonics(details) -> dict:
    """Amplitudes of the 3, 4 and 5/rev tip twist (deg) and tip flap deflection (mm) of
    blade 1 over the trimmed revolution."""
    if details.trim is None:
        return {}
    q = details.trim.revolution.q[:, 0, :]
    modal = details.setup.modal
    out = {}
    for name, shape, scale in (("twist_deg", modal.phi, np.degrees(1.0)),
                               ("flap_mm", modal.w, 1e3)):
        c = np.fft.rfft(q @ shape[:, -1]) * 2.0 / q.shape[0]
        out[name] = {n: round(float(abs(c[n])) * scale, 4) for n in (3, 4, 5)}
    return out


def _row(label: str, s: float, evaluated) -> dict:
    result, details = evaluated
    f = result.frequencies or {}
    per = dict(zip(f.get("kinds", []), f.get("all", []), strict=True))
    near = {k: {n: round(per[k] - n, 3) for n in (3, 4, 5)} for k in ("flap2", "torsion1")
            if k in per}
    obj = result.objectives or {}
    return {
        "group": label, "s": s, "converged": result.converged, "reason": result.reason,
        "J_V": obj.get("vibration"), "J_P": obj.get("power"),
        "hub_4rev": result.hub_loads_nbrev,
        "frequencies": {k: round(v, 4) for k, v in per.items()},
        "distance_to_n_rev": near,
        "tip_n_rev": _tip_harmonics(details),
        "stress_g": (result.constraints or {}).get("stress"),
        "hover_stability_g": (result.constraints or {}).get("hover_stability"),
    }


def baseline_variant(config, **changes):
    """BladeProperties of the baseline blade with fields of its section changed
    (:class:`~simulator.structure.baseline.BaselineSection`)."""
    from simulator.design import baseline_design
    from simulator.structure.baseline import BO105, baseline_stations
    from simulator.structure.blade import _spanwise, interval_edges

    base = baseline_stations(config, replace(BO105, **changes))
    edges = interval_edges(config)
    rows = [(a, b, next(v for lo, hi, v in base["rows"] if lo <= 0.5 * (a + b) <= hi))
            for a, b in zip(edges[:-1], edges[1:], strict=True)]
    return _spanwise(config, baseline_design(), edges, rows)


def calibration_variants() -> list[dict]:
    """The calibration changes of docs/structure.md: the baseline's section changed
    (with every inflow the baseline trims with), and the fixed parts' shear centre
    of the design section moved (the extreme designs and a 200-design scan)."""
    from simulator.config import config_from_dict
    from simulator.constraints import cheap_constraints_batch
    from simulator.design import baseline_design, validate_design
    from simulator.evaluate import evaluate_detailed
    from simulator.structure.baseline import BO105
    from simulator.structure.fast_modal import modal_frequencies
    from simulator.structure.scan import latin_hypercube_designs

    out = []
    design = {**baseline_design(), "mns": MARK}
    chord = config_from_dict({}).rotor.chord
    sections = {
        "baseline": {},
        "elastic axis 4.2 mm ahead of the quarter chord": {
            "elastic_axis_x": 0.25 - 0.004156 / chord},
        "GJ and polar inertia x 1.74": {"GJ": 1.74 * BO105.GJ,
                                        "polar_inertia": 1.74 * BO105.polar_inertia},
        "GJ and polar inertia x 0.6": {"GJ": 0.6 * BO105.GJ,
                                       "polar_inertia": 0.6 * BO105.polar_inertia},
        "centre of mass 0.6 mm ahead": {"cg_ahead": 0.0006},
        "centre of mass 2.0 mm ahead": {"cg_ahead": 0.0020},
    }
    for inflow in ("peters-he", "uniform", "pitt-peters"):
        config = config_from_dict({"models": {"inflow": inflow}})
        for label, changes in sections.items():
            if inflow != "peters-he" and label not in ("baseline", "elastic axis 4.2 mm ahead "
                                                       "of the quarter chord"):
                continue
            with blade_of_mark(baseline_variant(config, **changes)):
                out.append({"inflow": inflow, **_row(f"baseline section: {label}", 1.0,
                                                     evaluate_detailed(design, config))})
    walls = {"1/1/1": (1, 1, 1, 0.0), "1/1/1, m_ns 0.25": (1, 1, 1, 0.25),
             "1/1/12": (1, 1, 12, 0.0), "8/12/12, m_ns 0.25": (8, 12, 12, 0.25),
             "2/12/12": (2, 12, 12, 0.0)}
    X = latin_hypercube_designs(200, seed=0)
    for x_sc in (0.030, 0.040, 0.050):
        config = config_from_dict({"blade": {"fixed_shear_centre_x": x_sc}})
        f = modal_frequencies(config, X)
        scan = {k: [float(np.nanmin(f.frequency(k))), float(np.nanmax(f.frequency(k)))]
                for k in ("lag", "flap", "torsion")}
        feasible = float(np.mean(np.all(cheap_constraints_batch(config, X) <= 0, axis=1)))
        out.append({"fixed_shear_centre_x": x_sc, "scan": scan, "cheap_feasible": feasible})
        cases = {"4.000001 mm": {"t1_1": 4.0 + 1e-6}}
        for name, (t1, t2, t3, mns) in walls.items():
            cases[name] = {**{f"t{w}_{g}": t for w, t in ((1, t1), (2, t2), (3, t3))
                              for g in range(1, 5)}, "mns": mns}
        for name, d in cases.items():
            out.append({"fixed_shear_centre_x": x_sc,
                        **_row(name, 1.0, evaluate_detailed(validate_design(d), config))})
        print(json.dumps(out[-1]["J_V"]), flush=True)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fractions", type=float, nargs="+", default=[0.25, 0.5, 0.75, 1.0],
                        help="blend fractions of each group")
    parser.add_argument("--all-fractions", type=float, nargs="+",
                        default=[0.25, 0.5, 0.75, 1.0], help="blend fractions of all together")
    parser.add_argument("--groups", nargs="+", default=list(GROUPS), choices=list(GROUPS))
    parser.add_argument("--calibration", action="store_true",
                        help="evaluate the calibration changes instead of the blends")
    args = parser.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if args.calibration:
        t0 = time.process_time()
        rows = calibration_variants()
        print(json.dumps({"rows": rows, "cpu_s": time.process_time() - t0,
                          "load_average": os.getloadavg()}, indent=1))
        return 0
    from simulator.config import Config
    from simulator.design import baseline_design
    from simulator.evaluate import evaluate_detailed

    config = Config()
    design = {**baseline_design(), "mns": MARK}
    t0 = time.process_time()
    rows = [_row("baseline", 0.0, evaluate_detailed(baseline_design(), config))]
    # the box design next to the baseline, through the design vector (the check of s = 1)
    near = {**baseline_design(), "t1_1": 4.0 + 1e-6}
    rows.append(_row("box design, t1_1 = 4.000001 mm", 1.0, evaluate_detailed(near, config)))
    cases = [(g, s, {k: s for k in GROUPS[g]}) for g in args.groups for s in args.fractions]
    every = [k for g in GROUPS for k in GROUPS[g]]
    cases += [("all", s, {k: s for k in every}) for s in args.all_fractions]
    # the box design with one group kept at the baseline's
    cases += [(f"all but {g}", 1.0, {k: 0.0 if k in GROUPS[g] else 1.0 for k in every})
              for g in args.groups]
    for label, s, fraction in cases:
        with blade_of_mark(blended_properties(config, fraction)):
            rows.append(_row(label, s, evaluate_detailed(design, config)))
        print(json.dumps({k: rows[-1][k] for k in ("group", "s", "J_V", "converged")}),
              flush=True)
    base = rows[0]["J_V"]
    for r in rows:
        r["J_V_change"] = None if r["J_V"] is None or base is None else r["J_V"] / base - 1.0
    print(json.dumps({"rows": rows, "cpu_s": time.process_time() - t0,
                      "load_average": os.getloadavg()}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
