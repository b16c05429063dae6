"""The reproduction's report: the paper's Tables 3-6 and Figs. 6-7 from our studies.

Every reduction is percent relative to the uncontrolled baseline blade of the
passive study (positive: lower than the baseline), as in the paper. Designs
are labelled as the paper does: P1, P2, ... the passive Pareto designs from the
best vibration to the best power design; C1, C2, ... the combined approach's
Pareto configurations in the same order. Each table is followed by the
paper's own (:mod:`services.paper.data`).
"""

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from optimizer.pareto import non_dominated
from services.paper import data as paper
from services.paper.plan import Reproduction
from services.states import EvaluationState
from services.store import Evaluation, Store
from services.studies.driver import Driver
from services.studies.report import trust_section
from services.studies.results import is_feasible, result_of
from services.studies.spec import StudySpec
from simulator.design import STRUCTURAL_NAMES

HUB_COMPONENTS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")


@dataclass(frozen=True)
class Point:
    """One evaluated configuration (a blade design, uncontrolled or with a W_alpha)."""

    label: str
    w_alpha: float | None
    vibration: float
    power: float
    uncontrolled: tuple[float, float] | None
    lag1: float
    flap1: float
    torsion1: float
    theta1_deg: float
    theta2_deg: float
    hub: dict
    evaluation_id: int
    blade: tuple


def _blade(e: Evaluation) -> tuple:
    return tuple(round(float(e.design[n]), 12) for n in STRUCTURAL_NAMES)


def _number(value: float | None) -> float:
    return math.nan if value is None else float(value)


def _point(e: Evaluation, label: str) -> Point:
    r = result_of(e)
    control, f = r.control, r.frequencies
    unc = control.uncontrolled if control is not None else None
    return Point(
        label,
        None if control is None else control.w_alpha,
        r.objectives["vibration"],
        r.objectives["power"],
        None if unc is None else (unc.vibration, unc.power),
        math.nan if f is None else _number(f.lag1),
        math.nan if f is None else _number(f.flap1),
        math.nan if f is None else _number(f.torsion1),
        float(e.design["theta1_deg"]),
        float(e.design["theta2_deg"]),
        dict(r.hub_loads_nbrev or {}),
        e.id,
        _blade(e),
    )


@dataclass
class StudyData:
    """A study's evaluations split by the role of their phase."""

    driver: Driver
    rows: list[Evaluation]

    @classmethod
    def load(cls, store: Store, study_id: int) -> "StudyData":
        spec = StudySpec.model_validate(store.get_study(study_id).spec)
        return cls(Driver(spec), store.study_evaluations(study_id))

    def role(self, e: Evaluation):
        return self.driver.phases[e.phase]

    def feasible(self, role: str, controlled: bool | None = None) -> list[Evaluation]:
        names = self.driver.objectives
        out = []
        for e in self.rows:
            phase = self.role(e)
            if phase.role != role or not is_feasible(e, names):
                continue
            if role == "ego" and phase.group != 0:
                continue
            if controlled is not None and (phase.control is not None) != controlled:
                continue
            out.append(e)
        return out


def _front(points: list[Point]) -> list[Point]:
    """The non-dominated points, best vibration first (duplicates of a configuration once)."""
    if not points:
        return []
    Y = np.array([[p.vibration, p.power] for p in points])
    keep = [points[i] for i in np.flatnonzero(non_dominated(Y))]
    unique = {}
    for p in sorted(keep, key=lambda p: (p.vibration, p.power, p.evaluation_id)):
        unique.setdefault((p.blade, p.w_alpha), p)
    return list(unique.values())


def _labelled_front(rows: list[Evaluation], prefix: str) -> list[Point]:
    front = _front([_point(e, "") for e in rows])
    return [_relabel(p, f"{prefix}{i + 1}") for i, p in enumerate(front)]


def _relabel(p: Point, label: str) -> Point:
    return Point(label, *(getattr(p, f) for f in Point.__dataclass_fields__ if f != "label"))


def _label_of(blade: tuple, named: list[Point]) -> str:
    for p in named:
        if p.blade == blade:
            return p.label
    return "?"


@dataclass
class PaperResults:
    """Everything the report shows, computed from the three studies."""

    baseline: Point
    baseline_controlled: list[Point]
    table3: list[Point]
    sequential: list[Point]
    table4: list[Point]
    table5: list[Point]
    combined: list[Point]
    table6: list[Point]
    counts: dict


def collect(store: Store, study_ids: dict[str, int]) -> PaperResults:
    """Tables 3-6 of our studies (``study_ids``: kind -> study id)."""
    passive = StudyData.load(store, study_ids["passive"])
    sequential = StudyData.load(store, study_ids["sequential"])
    combined = StudyData.load(store, study_ids["combined"])
    base_rows = passive.feasible("baseline", controlled=False) or [
        e for e in passive.rows if passive.role(e).role == "baseline"]
    base = result_of(base_rows[0]) if base_rows else None
    if base is None or not base.converged:
        raise RuntimeError("the baseline blade of the passive study did not trim")
    baseline = _point(base_rows[0], "baseline")
    table3 = _labelled_front(passive.feasible("ego"), "P")
    seq_front = _labelled_front(sequential.feasible("ego"), "P")
    seq_points = [_point(e, _label_of(_blade(e), seq_front)) for e in sequential.feasible("sweep")]
    table5 = _labelled_front(combined.feasible("ego"), "C")
    comb_points = table5 + [
        _point(e, _label_of(_blade(e), table5)) for e in combined.feasible("sweep")]
    counts = {}
    for kind, data in (("passive", passive), ("sequential", sequential),
                       ("combined", combined)):
        done = [e for e in data.rows if e.state == EvaluationState.DONE]
        counts[kind] = {
            "evaluations": len(data.rows),
            "computed": sum(1 for e in done if not (e.reason or "").startswith("reused")),
            "reused": sum(1 for e in done if (e.reason or "").startswith("reused")),
            "failed": sum(1 for e in data.rows if e.state == EvaluationState.FAILED),
            "not_trimmed": sum(1 for e in done if not result_of(e).converged),
            "eval_wall_s": sum(e.wall_s or 0.0 for e in done),
            "controlled": sum(1 for e in data.rows if data.role(e).control is not None),
        }
    return PaperResults(
        baseline=baseline,
        baseline_controlled=sorted(
            (_point(e, "baseline") for e in sequential.feasible("baseline", controlled=True)),
            key=lambda p: p.w_alpha),
        table3=table3,
        sequential=seq_points,
        table4=_front(seq_points),
        table5=table5,
        combined=comb_points,
        table6=_front(seq_points + comb_points),
        counts=counts,
    )


def reduction(value: float, base: float) -> float:
    """Percent reduction of ``value`` relative to ``base`` (positive: lower)."""
    return 100.0 * (1.0 - value / base)


def _table(header: list[str], rows: list[list]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def _num(x: float) -> str:
    return "n/a" if not math.isfinite(x) else f"{x:+.2f}"


def _pct(x: float) -> str:
    return f"{x:.2f}%"


def _w(p: Point) -> str:
    return "-" if p.w_alpha is None else f"{p.w_alpha:.2f}"


def _reductions(p: Point, base: Point) -> list[str]:
    return [_pct(reduction(p.vibration, base.vibration)), _pct(reduction(p.power, base.power))]


def checks(res: PaperResults) -> dict[str, tuple[bool, str]]:
    """The paper's qualitative findings, tested on our results: name -> (holds, evidence)."""
    b = res.baseline
    out = {}
    t3 = res.table3
    if t3:
        vib, pw = t3[0], t3[-1]
        out["conflicting objectives (best-vibration and best-power designs differ)"] = (
            vib.blade != pw.blade,
            f"{vib.label}: {_pct(reduction(vib.vibration, b.vibration))} vibration, "
            f"{_pct(reduction(vib.power, b.power))} power; {pw.label}: "
            f"{_pct(reduction(pw.vibration, b.vibration))} vibration, "
            f"{_pct(reduction(pw.power, b.power))} power")
        both = [p for p in t3 if p.vibration < b.vibration and p.power < b.power]
        out["a passive design lowers both objectives"] = (
            bool(both), ", ".join(f"{p.label} ({'/'.join(_reductions(p, b))})" for p in both)
            or "none of the passive Pareto designs")
        best_passive = min(p.vibration for p in t3)
        best_flap = min((p.vibration for p in res.sequential), default=math.inf)
        out["the flap adds vibration reduction beyond the passive designs"] = (
            best_flap < best_passive,
            f"best passive {_pct(reduction(best_passive, b.vibration))}, best with the flap "
            f"{_pct(reduction(best_flap, b.vibration)) if math.isfinite(best_flap) else 'n/a'}")
    if res.baseline_controlled:
        front = res.table6
        beaten = [q for q in res.baseline_controlled
                  if not any(p.vibration <= q.vibration and p.power <= q.power for p in front)]
        out["the baseline with the flap is inferior to the optimized configurations (Fig. 7)"] = (
            not beaten, "every baseline point is dominated by a Table 6 configuration"
            if not beaten else "not dominated: " + ", ".join(
                f"W_α {q.w_alpha:.2f} ({'/'.join(_reductions(q, b))})" for q in beaten))
    missed = sorted({p.label for p in res.table6 if p.label.startswith("C")})
    out["the combined approach finds Pareto configurations the sequential one misses"] = (
        bool(missed), ", ".join(missed) + " in Table 6" if missed else "no C design in Table 6")
    return out


def comparison(res: PaperResults) -> list[tuple[str, float, float]]:
    """Headline numbers, ours against the paper's: (quantity, ours, paper), percent.

    NaN where our studies have no such design (e.g. no passive design lowers
    both objectives).
    """
    b = res.baseline

    def vib(p):
        return reduction(p.vibration, b.vibration)

    def pw(p):
        return reduction(p.power, b.power)

    nan = math.nan
    rows = []
    t3 = res.table3
    best_v = t3[0] if t3 else None
    best_p = t3[-1] if t3 else None
    both = [p for p in t3 if vib(p) > 0 and pw(p) > 0]
    trade = max(both, key=lambda p: min(vib(p), pw(p))) if both else None
    rows.append(("best passive vibration reduction (P1)", vib(best_v) if t3 else nan, 34.24))
    rows.append(("  its power reduction", pw(best_v) if t3 else nan, -13.91))
    rows.append(("best passive power reduction (last P)", pw(best_p) if t3 else nan, 3.30))
    rows.append(("  its vibration reduction", vib(best_p) if t3 else nan, -30.43))
    name = f"{trade.label}, " if trade else ""
    rows.append((f"passive trade-off ({name}largest smaller reduction; paper: P2): "
                 "vibration reduction", vib(trade) if trade else nan, 9.82))
    rows.append(("  its power reduction", pw(trade) if trade else nan, 2.64))
    if t3:
        on_p1 = [p for p in res.sequential if p.blade == best_v.blade]
        extra = max((vib(p) for p in on_p1), default=nan) - vib(best_v)
    else:
        extra = nan
    rows.append(("flap on P1: extra vibration reduction (points)", extra, 22.83))
    rows.append(("best vibration reduction, any configuration",
                 max((vib(p) for p in res.table6), default=nan), 57.07))
    rows.append(("best power reduction, any configuration",
                 max((pw(p) for p in res.table6), default=nan), 6.09))
    rows.append(("baseline with the flap, W_alpha = 1: vibration reduction",
                 next((vib(p) for p in res.baseline_controlled if p.w_alpha == 1.0), nan), nan))
    return rows


def _hub_chart(res: PaperResults, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [("baseline", res.baseline)]
    if res.table3:
        rows.append((f"{res.table3[0].label} (best vibration)", res.table3[0]))
        both = [p for p in res.table3
                if p.vibration < res.baseline.vibration and p.power < res.baseline.power]
        if both:
            trade = max(both, key=lambda p: min(reduction(p.vibration, res.baseline.vibration),
                                                reduction(p.power, res.baseline.power)))
            rows.append((f"{trade.label} (trade-off)", trade))
        if len(res.table3) > 1:
            rows.append((f"{res.table3[-1].label} (best power)", res.table3[-1]))
    fig, ax = plt.subplots(figsize=(7.5, 4.0))
    width = 0.8 / len(rows)
    x = np.arange(len(HUB_COMPONENTS))
    for i, (name, p) in enumerate(rows):
        ax.bar(x + (i - (len(rows) - 1) / 2) * width,
               [abs(p.hub.get(c, math.nan)) for c in HUB_COMPONENTS], width, label=name)
    ax.set_xticks(x, [f"{c[0]}4{c[1].upper()}" for c in HUB_COMPONENTS])
    ax.set_ylabel("4/rev hub load (non-dimensional)")
    _finish(fig, ax, "Vibratory hub loads of the passive designs (cf. paper Fig. 6)", path)


def _finish(fig, ax, title: str, path: Path) -> None:
    import matplotlib.pyplot as plt

    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _pareto_chart(res: PaperResults, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    b = res.baseline

    def xy(points):
        return ([reduction(p.vibration, b.vibration) for p in points],
                [reduction(p.power, b.power) for p in points])

    fig, ax = plt.subplots(figsize=(7.0, 5.0))
    ax.plot(*xy(res.sequential), "s", color="tab:blue", alpha=0.6, label="sequential")
    ax.plot(*xy(res.combined), "^", color="tab:green", alpha=0.6, label="combined")
    ax.plot(*xy(res.table3), "o", mfc="none", color="0.4", label="passive Pareto (Table 3)")
    ax.plot(*xy(res.baseline_controlled), "x", color="k", ms=8, label="baseline with the flap")
    ax.plot([0.0], [0.0], "*", color="k", ms=10, label="baseline")
    front = sorted(res.table6, key=lambda p: p.vibration)
    ax.plot(*xy(front), "-", color="tab:red", label="Pareto front (Table 6)")
    for p in front:
        ax.annotate(f"{p.label} {_w(p)}", (reduction(p.vibration, b.vibration),
                                            reduction(p.power, b.power)), fontsize=7)
    pf = sorted(paper.TABLE_6, key=lambda r: -r.vibration_reduction)
    ax.plot([r.vibration_reduction for r in pf], [r.power_reduction for r in pf], "--",
            color="tab:purple", alpha=0.7, label="paper's Pareto front (Table 6)")
    ax.axhline(0, color="0.8", lw=0.8)
    ax.axvline(0, color="0.8", lw=0.8)
    ax.set_xlabel("vibration reduction, % of baseline J_V")
    ax.set_ylabel("power reduction, % of baseline J_P")
    _finish(fig, ax, "Active/passive configurations (cf. paper Fig. 7)", path)


def timing(store: Store, study_ids: dict[str, int]) -> tuple[float, dict[str, float]]:
    """Wall time from the first study's submission to the last one's end, and when
    each study ended after that start, s (from the store: a report written again
    later, or after a resumed run, keeps them)."""
    studies = {k: store.get_study(i) for k, i in study_ids.items()}
    start = min(s.created_at for s in studies.values())
    ends = {k: (s.finished_at - start).total_seconds() for k, s in studies.items()
            if s.finished_at is not None}
    return max(ends.values(), default=math.nan), ends


def write_paper_report(store: Store, run: Reproduction, out_dir: str | Path,
                       command: str = "rotoropt reproduce") -> Path:
    """Write ``report.md``, ``fig6_hub_loads.png``, ``fig7_pareto.png`` and ``results.json``."""
    res = collect(store, run.study_ids)
    wall_s, stage_s = timing(store, run.study_ids)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    b = res.baseline
    lines = ["# Reproduction of Glaz, Friedmann & Liu (AIAA 2008-2178), section IV", "",
             f"Command: `{command}`; {run.workers} workers; wall time {wall_s:.0f} s "
             f"({wall_s / 60:.1f} min) from the first submission to the last study's end.",
             "",
             f"Baseline blade (uncontrolled): J_V = {b.vibration:.5f}, J_P = C_P = "
             f"{b.power:.4e}; lag {b.lag1:.3f}, flap {b.flap1:.3f}, torsion "
             f"{b.torsion1:.3f} /rev. Reductions are relative to it (positive: lower).", ""]

    lines += ["## Findings of the paper, tested on ours", ""]
    lines += _table(["finding", "holds", "evidence"],
                    [[k, "yes" if ok else "**no**", ev] for k, (ok, ev) in checks(res).items()])

    lines += ["", "## Ours against the paper's (percent of the baseline)", ""]
    lines += _table(["quantity", "ours", "paper", "difference (points)"], [
        [q, _num(o), _num(pp), _num(o - pp)] for q, o, pp in comparison(res)])
    lines += ["", "Known differences of the model (docs/reproduction.md discusses them): "
              "Peters-He inflow instead of the paper's free wake (the free wake, "
              "[models] inflow = \"free-wake\", is available but slower and less robust: "
              "docs/inflow.md); the baseline is its own BO-105-like property set and the "
              "designs a box-dominated section (docs/structure.md), so most designs start "
              "well below the baseline's vibration; the flap is added to every blade, "
              "uncontrolled values include its mass.", ""]
    lines += ["", "## Table 3: best trade-off passive designs", ""]
    freq = ["ω_L1 (/rev)", "ω_F1 (/rev)", "ω_T1 (/rev)", "θ_1", "θ_2"]
    lines += _table(["design", "vibration reduction", "power reduction", *freq], [
        [p.label, *_reductions(p, b), f"{p.lag1:.3f}", f"{p.flap1:.3f}", f"{p.torsion1:.3f}",
         f"{p.theta1_deg:.2f}°", f"{p.theta2_deg:.2f}°"] for p in res.table3])
    lines += ["", "Paper:", ""]
    lines += _table(["design", "vibration reduction", "power reduction", *freq], [
        [r.label, _pct(r.vibration_reduction), _pct(r.power_reduction), r.lag1, r.flap1,
         r.torsion1, f"{r.theta1_deg:.2f}°", f"{r.theta2_deg:.2f}°"] for r in paper.TABLE_3])
    lines += ["", "![Fig. 6](fig6_hub_loads.png)", ""]
    lines += _table(["design", *HUB_COMPONENTS], [
        [p.label, *(f"{p.hub.get(c, math.nan):.5f}" for c in HUB_COMPONENTS)]
        for p in [b, *res.table3]])

    def config_table(points):
        return _table(["design", "W_α", "vibration reduction", "power reduction"],
                      [[p.label, _w(p), *_reductions(p, b)] for p in points])

    def paper_config_table(rows):
        return _table(["design", "W_α", "vibration reduction", "power reduction"],
                      [[r.label, f"{r.w_alpha:.2f}", _pct(r.vibration_reduction),
                        _pct(r.power_reduction)] for r in rows])

    lines += ["", "## Table 4: best trade-offs of the sequential approach", "",
              f"The flap added to {len({p.blade for p in res.sequential})} passive Pareto "
              f"designs at {len({p.w_alpha for p in res.sequential})} W_α settings "
              f"({len(res.sequential)} configurations); their non-dominated set:", ""]
    lines += config_table(res.table4)
    lines += ["", "Paper:", ""] + paper_config_table(paper.TABLE_4)

    lines += ["", "## Table 5: combined approach (Pareto configurations of its EGO runs)", ""]
    head5 = ["design", "W_α", "vibration red. (controlled)", "power red. (controlled)",
             "vibration red. (uncontrolled)", "power red. (uncontrolled)", *freq]
    lines += _table(head5, [
        [p.label, _w(p), *_reductions(p, b),
         *(_pct(reduction(u, base)) for u, base in zip(p.uncontrolled or (math.nan,) * 2,
                                                       (b.vibration, b.power), strict=True)),
         f"{p.lag1:.3f}", f"{p.flap1:.3f}", f"{p.torsion1:.3f}", f"{p.theta1_deg:.2f}°",
         f"{p.theta2_deg:.2f}°"] for p in res.table5])
    lines += ["", "Paper:", ""]
    lines += _table(head5, [
        [r.label, f"{r.w_alpha:.2f}", _pct(r.vibration_reduction), _pct(r.power_reduction),
         _pct(r.vibration_reduction_uncontrolled), _pct(r.power_reduction_uncontrolled),
         r.lag1, r.flap1, r.torsion1, f"{r.theta1_deg:.2f}°", f"{r.theta2_deg:.2f}°"]
        for r in paper.TABLE_5])

    lines += ["", "## Table 6: best trade-offs of both active/passive approaches", ""]
    lines += config_table(res.table6)
    lines += ["", "Paper:", ""] + paper_config_table(paper.TABLE_6)
    lines += ["", "Baseline blade with the flap (the baseline points of Fig. 7):", ""]
    lines += config_table(res.baseline_controlled)
    lines += ["", "![Fig. 7](fig7_pareto.png)", ""]

    for kind, study_id in run.study_ids.items():
        study = store.get_study(study_id)
        lines += trust_section((study.summary or {}).get("trust"),
                               f"## How far to trust the surrogates: {kind}")
        lines += ["", f"The {kind} study ended: {study.message}.", ""]

    lines += ["## Evaluations and wall time", ""]
    lines += _table(["study", "evaluations", "computed", "reused", "controlled", "failed",
                     "not trimmed", "evaluation CPU time (s)", "finished after (s)"], [
        [k, c["evaluations"], c["computed"], c["reused"], c["controlled"], c["failed"],
         c["not_trimmed"], f"{c['eval_wall_s']:.0f}", f"{stage_s.get(k, math.nan):.0f}"]
        for k, c in res.counts.items()])
    cpu = sum(c["eval_wall_s"] for c in res.counts.values())
    lines += ["", f"Evaluation time {cpu:.0f} s over {run.workers} workers "
              f"= {cpu / run.workers:.0f} s of the {wall_s:.0f} s wall time; the rest is "
              "the optimizer (kriging fits, infill searches), queueing and idle workers "
              "between batches.", ""]
    (out / "report.md").write_text("\n".join(lines) + "\n")
    _hub_chart(res, out / "fig6_hub_loads.png")
    _pareto_chart(res, out / "fig7_pareto.png")
    (out / "results.json").write_text(json.dumps({
        "study_ids": run.study_ids, "wall_s": wall_s, "stage_s": stage_s,
        "workers": run.workers, "counts": res.counts,
        "checks": {k: ok for k, (ok, _) in checks(res).items()},
        "comparison": [{"quantity": q.strip(), "ours": o, "paper": pp}
                       for q, o, pp in comparison(res)],
        "baseline": {"vibration": b.vibration, "power": b.power},
        "table3": [_row(p, b) for p in res.table3],
        "table4": [_row(p, b) for p in res.table4],
        "table5": [_row(p, b) for p in res.table5],
        "table6": [_row(p, b) for p in res.table6],
    }, indent=1))
    return out / "report.md"


def _row(p: Point, b: Point) -> dict:
    return {"label": p.label, "w_alpha": p.w_alpha, "evaluation_id": p.evaluation_id,
            "vibration_reduction": reduction(p.vibration, b.vibration),
            "power_reduction": reduction(p.power, b.power)}
