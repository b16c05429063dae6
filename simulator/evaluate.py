"""One evaluation of a blade design: modes, coupled trim/response, hub loads, stress.

``evaluate(design, config, control=None)`` returns the result contract of the
system spec (:class:`simulator.result.Result`). A design that cannot be
trimmed, whose response diverges or that runs past ``[numerics]
time_limit_s`` is a result too (``converged: false`` with the reason); only
bad input (an unknown design variable, a value out of bounds, a control mode
that does not exist) raises :class:`simulator.errors.InputError`.

Evaluations are deterministic: the same design and configuration give the
same numbers. Every design other than the baseline starts from the trim of
the baseline blade under the same configuration (controls and periodic
state), computed once per process and configuration (:func:`baseline_start`),
the collective shifted by the difference of the thrust-weighted pretwist;
its transition matrices and trim Jacobian are taken again on the design's
own blade (with the baseline's Jacobian a Newton step of most random
designs raised the residual, and the trim then took the Jacobian again
anyway: median 22 revolutions against 17 on ten random
designs, docs/response.md). A caller can pass another nearby design's trim
instead (:func:`warm_start` and ``start=``), which changes the result within
the trim and periodicity tolerances.

The hover aeroelastic stability (:mod:`simulator.rotor.stability`, paper sec.
II.E) is reported in ``stability`` (``min_damping`` = -max Re(lambda) over
the flap, lag and torsion modes, per rev, and every mode's eigenvalue) and
as the constraint ``constraints.hover_stability`` = max Re(lambda) +
``[constraints] damping_margin`` (Eq. 8, g <= 0 feasible).

Active control (``control=``, :mod:`simulator.control.plant`, docs/control.md):
the blade carries its trailing-edge flap and the relaxed adaptive HHC loop
is closed on the re-trimmed response, starting from the baseline's transfer
matrix and flap-equipped trim (:func:`baseline_transfer`, once per process
and configuration).
"""

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from simulator.aero import section as section_aero
from simulator.config import Config, config_from_dict
from simulator.constraints import cheap_constraints, ip_ratio
from simulator.control.plant import (
    ControlSpec,
    Transfer,
    hinge_moment_amplitude,
    identify,
    run_hhc,
)
from simulator.design import W_ALPHA, baseline_design, validate_design
from simulator.errors import InputError
from simulator.inflow.free_wake.rotor_wake import WakeState, to_steps
from simulator.result import Result
from simulator.rotor.aoa_map import aoa_map
from simulator.rotor.hub_loads import HubLoads, hub_loads
from simulator.rotor.march import Diverged, TimeLimitExceeded, compile_march
from simulator.rotor.setup import (
    RotorSetup,
    build_setup,
    rigid_flap_model,
    state_size,
    with_flap,
    with_inflow_table,
)
from simulator.rotor.stability import HoverStability, hover_stability
from simulator.rotor.stall import revolution_stall
from simulator.rotor.trim import RESIDUAL_NAMES, TrimResult, TrimStart, jacobian_at, solve
from simulator.rotor.wake_trim import WakeTrim, trim_with_wake
from simulator.structure.blade import blade_properties
from simulator.structure.modes import ModalModel, blade_modes
from simulator.structure.stress import StressResult, blade_stress


@dataclass(frozen=True)
class Details:
    """Everything behind a result, for plots and tests (None where not computed)."""

    modal: ModalModel | None
    setup: RotorSetup | None
    trim: TrimResult | None
    hub: HubLoads | None
    stress: StressResult | None
    wake: WakeTrim | None = None


def warm_start(details: Details) -> TrimStart | None:
    """The starting point for a nearby design (None if there is no trim)."""
    if details.trim is None:
        return None
    t = details.trim
    return TrimStart(t.controls, t.revolution.y_end, t.jacobian, sensitivity=t.sensitivity)


_BASELINE_STARTS: dict[str, TrimStart] = {}
_BASELINE_WAKES: dict[str, WakeState] = {}


def baseline_start(config: Config, deadline: float | None = None) -> TrimStart | None:
    """The baseline blade's trim under ``config`` (cached per process; None if it fails).

    Its Jacobian is computed again at the converged trim, so that it is
    accurate for the same blade's flap-equipped trim (:func:`baseline_transfer`;
    other blades take their own). ``deadline`` (``time.monotonic()``) bounds
    the computation, by default ``[numerics] time_limit_s`` from now.
    """
    key = config.model_dump_json()
    if key not in _BASELINE_STARTS:
        if deadline is None:
            _compile_kernels(config)
            deadline = time.monotonic() + config.numerics.time_limit_s
        result, details = _evaluate(baseline_design(), config, None, deadline)
        if not result.converged:
            return None
        t = details.trim
        try:
            jac, sens = jacobian_at(details.setup, config, t, deadline)
        except (TimeLimitExceeded, Diverged):
            return None
        _BASELINE_STARTS[key] = TrimStart(t.controls, t.revolution.y_end, jac, t.monodromy, sens)
        if details.wake is not None:
            _BASELINE_WAKES[key] = details.wake.wake
    return _BASELINE_STARTS[key]


def baseline_wake(config: Config) -> WakeState | None:
    """The baseline's converged free wake under ``config`` (after :func:`baseline_start`)."""
    return _BASELINE_WAKES.get(config.model_dump_json())


def _config(config) -> Config:
    if config is None:
        return Config()
    if isinstance(config, Config):
        return config
    return config_from_dict(config)


def _frequencies(modal: ModalModel) -> dict:
    def first(kind):
        f = modal.frequency(kind, 1)
        return None if math.isnan(f) else f

    return {
        "flap1": first("flap"),
        "lag1": first("lag"),
        "torsion1": first("torsion"),
        "all": [float(f) for f in modal.per_rev],
        "kinds": [f"{k}{i}" for k, i in zip(modal.kind, modal.index, strict=True)],
    }


_STABILITY: dict[tuple, HoverStability] = {}
_STABILITY_CACHE_SIZE = 64


def stability(config: Config, design: dict, modal: ModalModel | None = None) -> HoverStability:
    """Hover aeroelastic stability of ``design`` (cached per configuration and design).

    The controlled and uncontrolled evaluations of one design (and repeated
    evaluations in a study) share it: it does not depend on the flap or the
    forward-flight trim.
    """
    key = (config.model_dump_json(), tuple(sorted(design.items())))
    if key not in _STABILITY:
        if len(_STABILITY) >= _STABILITY_CACHE_SIZE:
            _STABILITY.pop(next(iter(_STABILITY)))
        _STABILITY[key] = hover_stability(config, design, modal)
    return _STABILITY[key]


def _stability_dict(stab: HoverStability) -> dict:
    return {
        "min_damping": stab.min_damping,
        "modes": [{"name": m.name, "real": m.real, "imag": m.imag} for m in stab.modes],
        "collective_deg": stab.collective_deg,
        "converged": stab.converged,
    }


def _power_scale(config: Config) -> float:
    """rho pi R^2 (Omega R)^3, W: J_P / this is C_P."""
    R = config.rotor.radius
    return config.flight.air_density * math.pi * R**2 * (config.rotor.omega * R)**3


def _control_dict(hhc, w_alpha: float, config: Config) -> dict:
    names = [f"{n}{cs}" for n in config.flap.harmonics for cs in ("c", "s")]
    return {
        "w_alpha": w_alpha,
        "harmonics_deg": {k: math.degrees(v) for k, v in zip(names, hhc.u, strict=True)},
        "max_deflection_deg": math.degrees(hhc.max_deflection),
        "iterations": hhc.iterations,
        "converged": bool(hhc.converged),
        "cost": hhc.cost,
        "cost_history": list(hhc.cost_history),
    }


def _trim_dict(trim: TrimResult, mode: str) -> dict:
    c = trim.controls
    return {
        "converged": bool(trim.converged),
        "residual": float(np.abs(trim.residuals).max()),
        "theta0": math.degrees(c.theta0),
        "theta1c": math.degrees(c.theta1c),
        "theta1s": math.degrees(c.theta1s),
        "alpha_shaft": math.degrees(c.alpha_shaft),
        "phi_shaft": math.degrees(c.phi_shaft),
        "theta_tail": math.degrees(c.theta_tail),
        "residuals": {n: float(v) for n, v in zip(RESIDUAL_NAMES, trim.residuals, strict=True)},
        "periodicity": float(trim.periodicity),
        "revolutions": round(float(trim.revolutions), 2),
        "mode": mode,
    }


def _w_alpha(control, design: dict, config: Config) -> float | None:
    """W_alpha of the requested control (None: no control); see :func:`evaluate`."""
    if control is None or control == "none":
        return None
    if control == "hhc":
        control = ControlSpec()
    elif isinstance(control, dict):
        unknown = set(control) - {"mode", "w_alpha"}
        if unknown:
            raise InputError("control", f"unknown key {sorted(unknown)[0]!r} (mode, w_alpha)")
        control = ControlSpec(**control)
    if not isinstance(control, ControlSpec) or control.mode != "hhc":
        raise InputError("control", f"unknown active control {control!r} (none or hhc)")
    w = control.w_alpha
    if w is None:
        w = design.get("w_alpha", config.control.w_alpha)
    if isinstance(w, bool) or not isinstance(w, (int, float)) or not (
            W_ALPHA.lower <= w <= W_ALPHA.upper):
        raise InputError("w_alpha", f"{w!r} is not a number in [0, 1]")
    return float(w)


_TRANSFERS: dict[str, tuple[Transfer, TrimStart]] = {}


def baseline_transfer(config: Config, deadline: float | None = None) -> Transfer | None:
    """HHC transfer matrix of the baseline blade with its flap (cached per process and config).

    Identified about the undeflected flap (:func:`simulator.control.plant.identify`),
    the trim started from :func:`baseline_start`; the starting T of every
    controlled evaluation (None if the baseline does not trim).
    """
    entry = _baseline_flap(config, deadline)
    return None if entry is None else entry[0]


def _baseline_flap(config: Config, deadline: float | None) -> tuple[Transfer, TrimStart] | None:
    """The baseline's transfer and the trim of the baseline with its undeflected flap."""
    key = config.model_dump_json(exclude={"control"})
    if key not in _TRANSFERS:
        base = baseline_start(config, deadline)
        if base is None:
            return None
        modal = blade_modes(config, baseline_design())
        setup = with_flap(build_setup(config, _response_modes(config, modal)),
                          np.zeros(2 * len(config.flap.harmonics)))
        wake = baseline_wake(config)
        if wake is not None:
            setup = with_inflow_table(setup, to_steps(wake.table, setup.steps_per_rev))
        try:
            trim = solve(setup, config, base, deadline=deadline)
            if not trim.converged:
                return None
            transfer = identify(setup, config, trim, deadline)
        except (TimeLimitExceeded, Diverged):
            return None
        start = TrimStart.of(trim, warmup=2)
        _TRANSFERS[key] = (transfer, start)
    return _TRANSFERS[key]


def _response_modes(config: Config, modal: ModalModel) -> ModalModel:
    if config.models.elastic:
        return modal
    return rigid_flap_model(modal, config.models.rigid_flap_frequency)


def _compile_kernels(config: Config) -> float:
    """Compile (or load from the cache) the compiled kernels once per process; seconds spent.

    The rotor march (:func:`simulator.rotor.march.compile_march`) and the
    section aerodynamics of the hover stability. A first evaluation in a
    process calls this before its time limit starts.
    """
    if _COMPILED:
        return 0.0
    t0 = time.monotonic()
    setup = build_setup(config, _response_modes(config, blade_modes(config, baseline_design())))
    compile_march(setup)
    section_aero.rates_and_loads(np.zeros((1, setup.layout.n_aero)), 100.0, 0.0, 0.05, 0.0, 0.0,
                                 0.3, 0.1, dynamic_stall=setup.dynamic_stall,
                                 unsteady=setup.unsteady)
    _COMPILED.append(time.monotonic() - t0)
    return _COMPILED[0]


_COMPILED: list[float] = []


def evaluate_detailed(design: dict | None = None, config=None, control=None,
                      start: TrimStart | None = None) -> tuple[Result, Details]:
    """:func:`evaluate`, also returning the :class:`Details` behind the result.

    The time limit starts after the compilation of the kernels
    (:func:`_compile_kernels`, the first evaluation in a process), which is
    reported as ``timing.compile_s`` of that result.
    """
    config = _config(config)
    design = validate_design(design)
    w_alpha = _w_alpha(control, design, config)
    design = {k: v for k, v in design.items() if k != W_ALPHA.name}
    compile_s = _compile_kernels(config)
    t0 = time.monotonic()
    deadline = t0 + config.numerics.time_limit_s
    from_baseline = False
    if start is None and (design != baseline_design() or w_alpha is not None):
        base = baseline_start(config, deadline)
        if w_alpha is not None and base is not None:
            flap = _baseline_flap(config, deadline)
            base = None if flap is None else flap[1]
        if base is not None:
            start, from_baseline = base, True
            if design != baseline_design():
                # the transition matrices, the trim Jacobian and the state sensitivity
                # are the baseline blade's own: another blade takes them again
                start = replace(start, monodromy=None, jacobian=None, sensitivity=None)
    result, details = _evaluate(design, config, start, deadline, w_alpha, from_baseline)
    timing = {"wall_s": time.monotonic() - t0}
    if compile_s:
        timing["compile_s"] = compile_s
    return replace(result, timing=timing), details


_BASELINE_TWISTS: dict[str, float] = {}


def _baseline_twist(config: Config) -> float:
    """:func:`_equivalent_twist` of the baseline under ``config`` (cached per process)."""
    key = config.model_dump_json()
    if key not in _BASELINE_TWISTS:
        _BASELINE_TWISTS[key] = _equivalent_twist(config, blade_properties(config,
                                                                           baseline_design()))
    return _BASELINE_TWISTS[key]


def _equivalent_twist(config: Config, props) -> float:
    """Thrust-weighted pretwist 3 int theta r^2 dr / (1 - x_c^3) over the lifting span, rad.

    Blade-element thrust grows with int theta r^2 dr (Johnson 1980, sec. 2.4):
    a design starting from the baseline's trim has its collective shifted by
    the difference, so that it does not start deep in stall (or far below
    the thrust) when its twist differs. ``props`` are the blade's
    :class:`~simulator.structure.blade.BladeProperties`.
    """
    cut = config.rotor.root_cutout
    x = np.linspace(cut, 1.0, 201)
    tw = props.at("twist", x * config.rotor.radius)
    return 3.0 * float(np.trapezoid(tw * x**2, x)) / (1.0 - cut**3)


def _evaluate(design: dict, config: Config, start: TrimStart | None,
              deadline: float, w_alpha: float | None = None,
              from_baseline: bool = False) -> tuple[Result, Details]:
    """The evaluation behind :func:`evaluate_detailed`; ``from_baseline``: ``start`` is
    the baseline's trim, its collective to be shifted by the pretwist difference."""
    t0 = time.monotonic()
    modal = setup = trim = hub = stress = wake = None
    free_wake = config.models.inflow == "free-wake"
    wake_start = None
    if free_wake and start is not None:
        wake_start = baseline_wake(config)
    out: dict = {"converged": False}
    try:
        modal = blade_modes(config, design)
        if from_baseline and start is not None:
            shift = _baseline_twist(config) - _equivalent_twist(config, modal.properties)
            c = start.controls
            start = replace(start, controls=replace(c, theta0=c.theta0 + shift))
        out["frequencies"] = _frequencies(modal)
        ratio = ip_ratio(config, design)
        out["constraints"] = dict(cheap_constraints(modal, config, design, ratio))
        out["autorotation"] = {"Ip_ratio": ratio}
        stab = stability(config, design, modal)
        out["stability"] = _stability_dict(stab)
        out["constraints"]["hover_stability"] = stab.constraint(config.constraints.damping_margin)
        setup = build_setup(config, _response_modes(config, modal))
        out["inflow"] = {"model": config.models.inflow, "states": setup.n_inflow}
        n_u = 2 * len(config.flap.harmonics)
        if w_alpha is not None:
            setup = with_flap(setup, np.zeros(n_u))
        if start is not None and start.state.shape != (state_size(setup),):
            start = None
        if free_wake:
            wake = _wake_trim(setup, config, start, wake_start, deadline)
            setup, trim = wake.setup, wake.trim
        else:
            trim = solve(setup, config, start, deadline=deadline)
        if w_alpha is not None and trim.converged and (wake is None or wake.converged):
            transfer = baseline_transfer(config, deadline)
            hub0 = hub_loads(setup, trim.revolution, trim.controls)
            hhc, point = run_hhc(setup, config, trim, w_alpha, transfer, deadline)
            setup, trim = point.setup, point.trim
            if wake is not None:
                # the wake of the controlled rotor, from the uncontrolled one
                wake = trim_with_wake(setup, config, TrimStart.of(trim), wake.wake, deadline)
                setup, trim = wake.setup, wake.trim
            out["control"] = _control_dict(hhc, w_alpha, config)
            out["control"]["hinge_moment_max_Nm"] = hinge_moment_amplitude(point, config)
            out["control"]["uncontrolled"] = {"vibration": hub0.J_V,
                                              "power": hub0.power_W / _power_scale(config)}
        out["trim"] = _trim_dict(trim, config.trim.mode)
        hub = hub_loads(setup, trim.revolution, trim.controls)
        rev, c = trim.revolution, trim.controls
        pitch = c.theta0 + c.theta1c * np.cos(rev.psi) + c.theta1s * np.sin(rev.psi)
        stress = blade_stress(config, setup.modal, rev.q[:, 0, :], rev.psi, pitch)
        out["constraints"]["stress"] = stress.g
        out["stress"] = {
            "von_mises_max_Pa": stress.max_Pa,
            "allowable_Pa": stress.allowable_Pa,
            "location": {"r_over_R": stress.r_over_R, "psi_deg": stress.psi_deg},
        }
        rho, R = config.flight.air_density, config.rotor.radius
        tip = config.rotor.omega * R
        f_scale = rho * math.pi * R**2 * tip**2
        torque = -float(hub.mean[5])
        CQ = torque / (f_scale * R)
        out["rotor"] = {
            "CT": float(hub.mean[2]) / f_scale,
            "CP": CQ,
            "CQ": CQ,
            "power_kW": hub.power_W / 1e3,
            "thrust_N": float(hub.mean[2]),
        }
        out["objectives"] = {"vibration": hub.J_V, "power": hub.power_W / _power_scale(config)}
        out["hub_loads_nbrev"] = dict(hub.nbrev)
        out["hub_loads_mean"] = {n: float(v) for n, v in zip(RESIDUAL_NAMES, hub.mean,
                                                             strict=True)}
        out["aoa_map"] = aoa_map(rev.psi, setup.r_a, rev.field("alpha")[:, 0, :],
                                 rev.field("mach")[:, 0, :])
        out["stall"] = revolution_stall(setup, rev, c)
        out["converged"] = trim.converged
        out["reason"] = trim.reason
        if wake is not None:
            out["inflow"]["wake"] = wake.summary()
            if trim.converged and not wake.converged:
                out["converged"] = False
                out["reason"] = wake.reason
    except TimeLimitExceeded:
        out["reason"] = f"time limit of {config.numerics.time_limit_s:g} s exceeded"
    except Diverged as err:
        out["reason"] = str(err)
    except (ArithmeticError, ValueError, np.linalg.LinAlgError, RuntimeError) as err:
        if isinstance(err, InputError):
            raise
        out["reason"] = f"{type(err).__name__}: {err}"
    out["timing"] = {"wall_s": time.monotonic() - t0}
    result = Result(**out)
    return result, Details(modal, setup, trim, hub, stress, wake)


def _wake_trim(setup: RotorSetup, config: Config, start: TrimStart | None,
               wake_start: WakeState | None, deadline: float) -> WakeTrim:
    """The trim with the free wake, from the baseline's trim and wake, else from a cold start.

    A design far from the baseline may not trim or settle from the
    baseline's wake (the frozen table of another loading); it is then
    started again from the momentum-theory table and a rigid wake, within
    the same deadline (``inflow.wake.cold_restart`` of the result).
    """
    if start is None and wake_start is None:
        return trim_with_wake(setup, config, None, None, deadline)
    try:
        warm = trim_with_wake(setup, config, start, wake_start, deadline)
        if warm.converged:
            return warm
    except Diverged:
        pass
    return replace(trim_with_wake(setup, config, None, None, deadline), cold_restart=True)


def evaluate(design: dict | None = None, config=None, control=None,
             start: TrimStart | None = None) -> Result:
    """Trimmed aeroelastic evaluation of a blade design (the result contract).

    Parameters
    ----------
    design : dict, optional
        Design vector (name -> value); missing names take the baseline.
    config : Config or dict, optional
        Simulator configuration (default: the paper's case).
    control : None, "none", "hhc", ControlSpec or dict, optional
        Active control of the trailing-edge flap (:mod:`simulator.control.plant`):
        ``"hhc"``, ``ControlSpec(w_alpha=...)`` or ``{"w_alpha": ...}`` close
        the relaxed adaptive HHC loop, each plant call re-trimmed; W_alpha
        is the control's, else the design vector's ``w_alpha`` (combined
        approach), else ``[control] w_alpha``. The result's ``control`` block
        gives the harmonics (deg), the largest deflection, the iterations
        and whether J_ACF stopped falling; objectives, hub loads, power,
        trim and stress are those of the controlled point.
    start : TrimStart, optional
        Trim of a nearby design to start from (see :func:`warm_start`).

    Returns
    -------
    Result
        ``result.to_dict()`` is the JSON of the system spec's result contract.

    Raises
    ------
    InputError
        Bad design vector, configuration or control mode (never for a design
        that fails to trim or diverges).
    """
    return evaluate_detailed(design, config, control, start)[0]
