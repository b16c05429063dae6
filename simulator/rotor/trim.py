"""Propulsive trim of the whole helicopter in steady level flight, coupled with the response.

Six equilibrium equations (three forces, three moments about the centre of
gravity) of the helicopter, with the main rotor's mean hub loads from the
aeroelastic response, the fuselage flat-plate drag, the weight at the CG and
the tail-rotor thrust (Johnson, *Helicopter Theory*, 1980, sec. 8.4; the
propulsive trim of Friedmann's codes, Glaz, Friedmann & Liu, AIAA 2008-2178,
sec. II.C and Fig. 4). Unknowns: collective theta_0, cyclics theta_1c and
theta_1s, forward shaft tilt alpha_s, shaft roll phi_s (towards the advancing
side) and the tail-rotor collective.

Geometry, in the hub frame (x aft, y starboard, z up along the shaft, origin
at the hub): the centre of gravity at (X_FC, 0, -Z_FC) R, the fuselage
aerodynamic centre at (X_FA, 0, -Z_FA) R (both positive aft and below the
hub, paper Table 1), the tail-rotor hub at (tail_arm, 0, tail_height) R. The
shaft is fixed in the fuselage; the hub frame is turned from the wind frame
(x along the free stream, z up) by the roll phi_s about x and the tilt
alpha_s about y, so that the free stream has no lateral component in the hub
frame: mu_x = mu cos alpha_s, lambda_free = mu sin alpha_s with mu = V / (Omega R).

Tail rotor: uniform-inflow blade-element thrust in edgewise flight,
C_T = (sigma a / 2) [theta (1/3 + mu^2 / 2) - lambda / 2] with the momentum
inflow lambda = C_T / (2 sqrt(mu^2 + lambda^2)) (Johnson 1980, sec. 5.2),
lift slope a = 5.73; its thrust points to starboard for a positive collective.

The equations are solved by Newton's method with a finite-difference
Jacobian of the mean hub loads (one revolution per column from the same
state) and Broyden updates, one revolution of the response per iteration,
so that the response and the trim converge together ("coupled trim"): after
each step the response is marched with fixed controls until it has settled
(periodicity error below ``SETTLE``) before the next residual is used. The
residuals are non-dimensional: forces / (rho pi R^2 (Omega R)^2) and moments
/ (rho pi R^3 (Omega R)^2), i.e. in units of C_T.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from simulator.config import Config
from simulator.inflow import momentum_inflow
from simulator.rotor.hub_loads import mean_aero_hub_loads
from simulator.rotor.march import (
    Diverged,
    Monodromy,
    Revolution,
    march_passage,
    march_revolution,
    monodromy,
    periodicity_error,
    shoot,
)
from simulator.rotor.setup import Controls, RotorSetup, initial_state

TAIL_LIFT_SLOPE = 5.73  # per rad (Johnson 1980, sec. 5.2)
RESIDUAL_NAMES = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
#: controls perturbed for the Jacobian (rad) and the largest Newton step (rad)
PERTURBATION = math.radians(0.25)
MAX_STEP = math.radians(6.0)
#: largest Newton step from a nearby design's trim (rad)
MAX_STEP_WARM = math.radians(2.0)
#: revolutions marched from the undeflected blades before the transition matrices
COLD_WARMUP = 2
#: a Newton step is taken only once the response has settled to this
#: periodicity error, so that the residual is not that of a transient
SETTLE = 1e-4
#: far from trim a step is taken as soon as the periodicity error is below
#: this multiple of the residual (the transient then matters little)
SETTLE_RATIO = 300.0
#: Broyden updates only follow steps smaller than this (rad)
BROYDEN_MAX_STEP = math.radians(0.5)


def _rotation(alpha_s: float, phi_s: float) -> np.ndarray:
    """Matrix taking hub-frame components to wind-frame components."""
    ca, sa = math.cos(alpha_s), math.sin(alpha_s)
    cp, sp = math.cos(phi_s), math.sin(phi_s)
    r_y = np.array([[ca, 0.0, -sa], [0.0, 1.0, 0.0], [sa, 0.0, ca]])
    r_x = np.array([[1.0, 0.0, 0.0], [0.0, cp, sp], [0.0, -sp, cp]])
    return r_x @ r_y


def tail_rotor_thrust(config: Config, theta_tail: float) -> float:
    """Tail-rotor thrust (N, to starboard) at collective ``theta_tail`` (rad)."""
    fus, flight, rotor = config.fuselage, config.flight, config.rotor
    omega_t = fus.tail_rpm * 2.0 * math.pi / 60.0
    tip = omega_t * fus.tail_radius
    mu = flight.mu * rotor.omega * rotor.radius / tip
    k = 0.5 * fus.tail_solidity * TAIL_LIFT_SLOPE
    lam = 0.05 * math.copysign(1.0, theta_tail) if theta_tail else 0.0
    for _ in range(50):
        ct = k * (theta_tail * (1.0 / 3.0 + 0.5 * mu**2) - 0.5 * lam)
        g = lam - ct / (2.0 * math.sqrt(mu**2 + lam**2 + 1e-12))
        dct = -0.5 * k
        s = math.sqrt(mu**2 + lam**2 + 1e-12)
        dg = 1.0 - (dct * s - ct * lam / s) / (2.0 * s**2)
        step = g / dg
        lam -= step
        if abs(step) < 1e-12:
            break
    ct = k * (theta_tail * (1.0 / 3.0 + 0.5 * mu**2) - 0.5 * lam)
    return flight.air_density * math.pi * fus.tail_radius**2 * tip**2 * ct


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of two 3-vectors (np.cross takes some 50 us for one pair)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def equilibrium_residual(config: Config, controls: Controls, rotor_loads: np.ndarray) -> np.ndarray:
    """The six equilibrium residuals of the helicopter, non-dimensional (C_T units).

    Parameters
    ----------
    config : Config
    controls : Controls
    rotor_loads : (6,) array
        Mean hub loads of the main rotor in the hub frame: forces (N) and
        moments about the hub (N m).

    Returns
    -------
    (6,) array
        Net force (x, y, z) and net moment about the CG (x, y, z) on the
        helicopter, hub-frame components.
    """
    rotor, fus, flight = config.rotor, config.fuselage, config.flight
    R, rho = rotor.radius, flight.air_density
    tip = rotor.omega * R
    area = math.pi * R**2
    V = flight.mu * tip
    weight = flight.CW * rho * area * tip**2
    drag = 0.5 * rho * V**2 * fus.cdf * area
    rot = _rotation(controls.alpha_shaft, controls.phi_shaft)
    f_rotor = rotor_loads[:3]
    m_rotor = rotor_loads[3:]
    f_drag = rot.T @ np.array([drag, 0.0, 0.0])
    f_weight = rot.T @ np.array([0.0, 0.0, -weight])
    f_tail = np.array([0.0, tail_rotor_thrust(config, controls.theta_tail), 0.0])
    p_cg = np.array([fus.x_fc, 0.0, -fus.z_fc]) * R
    p_fa = np.array([fus.x_fa, 0.0, -fus.z_fa]) * R
    p_tr = np.array([fus.tail_arm, 0.0, fus.tail_height]) * R
    force = f_rotor + f_drag + f_weight + f_tail
    moment = (m_rotor + _cross(-p_cg, f_rotor) + _cross(p_fa - p_cg, f_drag)
              + _cross(p_tr - p_cg, f_tail))
    f_scale = rho * area * tip**2
    return np.concatenate([force / f_scale, moment / (f_scale * R)])


def initial_controls(config: Config) -> Controls:
    """Starting controls from momentum theory and rigid flapping (Johnson 1980, ch. 5).

    Shaft tilt balancing the fuselage drag, collective from the blade-element
    thrust with Glauert's inflow, longitudinal cyclic cancelling the
    blow-back, tail-rotor collective from the rotor torque of momentum theory.
    """
    rotor, flight = config.rotor, config.flight
    if config.trim.mode == "fixed-controls":
        t = config.trim
        return Controls(math.radians(t.theta0_deg), math.radians(t.theta1c_deg),
                        math.radians(t.theta1s_deg), math.radians(t.alpha_shaft_deg))
    mu, CW, sigma = flight.mu, flight.CW, rotor.solidity
    a = 2.0 * math.pi
    alpha = math.atan(0.5 * mu**2 * config.fuselage.cdf / CW)
    mu_x = mu * math.cos(alpha)
    lam = momentum_inflow(CW, mu_x, mu * math.sin(alpha))[1]
    theta0 = (2.0 * CW / (sigma * a) + 0.5 * lam) / (1.0 / 3.0 + 0.5 * mu_x**2)
    theta1s = -(8.0 / 3.0 * mu_x * theta0 - 2.0 * mu_x * lam) / (1.0 + 1.5 * mu_x**2)
    cp = lam * CW + sigma * rotor.cd0 / 8.0 * (1.0 + 4.65 * mu**2)
    torque = cp * flight.air_density * math.pi * rotor.radius**3 * (rotor.omega * rotor.radius)**2
    need = torque / (config.fuselage.tail_arm * rotor.radius)
    lo, hi = -0.5, 0.7
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if tail_rotor_thrust(config, mid) < need:
            lo = mid
        else:
            hi = mid
    return Controls(theta0, 0.0, theta1s, alpha, 0.0, 0.5 * (lo + hi))


@dataclass
class TrimHistory:
    """One entry per revolution of the coupled trim."""

    controls: list = field(default_factory=list)
    residual: list = field(default_factory=list)
    periodicity: list = field(default_factory=list)


@dataclass(frozen=True)
class TrimResult:
    """Outcome of the coupled trim/response.

    Attributes
    ----------
    converged : bool
        Residuals under ``trim_tol`` and the response periodic to
        ``periodicity_tol`` (fixed controls: periodic only).
    controls : Controls
    residuals : (6,) array
        Equilibrium residuals of the last revolution (C_T units).
    periodicity : float
        Periodicity error of the last revolution.
    revolution : Revolution
        The last revolution (periodic when converged).
    history : TrimHistory
    revolutions : float
        Revolutions marched (including the transition matrices' and the
        Jacobian's blade passages).
    reason : str
        Why it did not converge ("" when it did).
    jacobian : (6, 6) array or None
        The last Jacobian of the settled residuals (for a warm start).
    monodromy : Monodromy or None
        The transition matrices used by the shooting (for a warm start of the
        same blade).
    sensitivity : (n_z, 6) array or None
        d z / d controls of the periodic modal states (per rad), with the
        Jacobian.
    """

    converged: bool
    controls: Controls
    residuals: np.ndarray
    periodicity: float
    revolution: Revolution
    history: TrimHistory
    revolutions: float
    reason: str
    jacobian: np.ndarray | None
    monodromy: Monodromy | None = None
    sensitivity: np.ndarray | None = None


def settled_jacobian(setup: RotorSetup, config: Config, y: np.ndarray, mono: Monodromy,
                     controls: Controls, deadline: float | None = None
                     ) -> tuple[np.ndarray, np.ndarray, int]:
    """Jacobian of the settled residuals (6, 6), the state sensitivity and the passages marched.

    At a (nearly) periodic state ``y``, for each main-rotor control j one
    blade passage with the control perturbed gives the change B_j of the
    passage map; the periodic modal states move by S_j = (I - A)^-1 B_j (A
    the passage's transition matrix); a passage from ``y + S_j`` with the
    perturbed control gives the residual of the settled response. Two
    passages per control and one at ``controls``: 2.25 revolutions for four
    blades, where marching each column to its settled value took 4-8
    revolutions. The shaft-roll and tail-rotor columns only change the
    algebraic terms (the response does not depend on them).
    """
    n = mono.passage.shape[0]
    gain = np.linalg.inv(np.eye(n) - mono.passage)
    base = march_passage(setup, y, controls, deadline)
    loads = mean_aero_hub_loads(setup, base)
    res = equilibrium_residual(config, controls, loads)
    jac = np.zeros((6, 6))
    sens = np.zeros((n, 6))
    x = controls.as_array()
    for j in range(6):
        xp = x.copy()
        xp[j] += PERTURBATION
        cj = Controls.from_array(xp)
        if j < 4:
            moved = march_passage(setup, y, cj, deadline).y_end
            sens[:, j] = gain @ (moved[:n] - base.y_end[:n]) / PERTURBATION
            yj = y.copy()
            yj[:n] += PERTURBATION * sens[:, j]
            loads_j = mean_aero_hub_loads(setup, march_passage(setup, yj, cj, deadline))
        else:
            loads_j = loads
        jac[:, j] = (equilibrium_residual(config, cj, loads_j) - res) / PERTURBATION
    return jac, sens, 9


def jacobian_at(setup: RotorSetup, config: Config, trim: "TrimResult",
                deadline: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Settled Jacobian and state sensitivity at a converged trim (for nearby designs)."""
    mono = trim.monodromy
    if mono is None:
        mono = monodromy(setup, trim.revolution.y_end, trim.controls, deadline)[0]
    jac, sens, _ = settled_jacobian(setup, config, trim.revolution.y_end, mono, trim.controls,
                                    deadline)
    return jac, sens


@dataclass(frozen=True)
class TrimStart:
    """Where a trim starts: a converged trim of a nearby problem (controls, state, Jacobian).

    A nearby design's trim, the same design with the flap moved, or the same
    rotor with an updated inflow table (the free-wake seam,
    :mod:`simulator.inflow`): the response continues from ``state``.

    Attributes
    ----------
    controls : Controls
    state : (n_y,) array
        The periodic state at psi = 0 (``revolution.y_end`` of that trim).
    jacobian : (6, 6) array or None
        Its trim Jacobian (None: computed again).
    monodromy : Monodromy or None
        Its transition matrices, valid for the same blade only (None:
        computed again).
    sensitivity : (n_z, 6) array or None
        Its d z / d controls (moves the state with a control step).
    warmup : int
        Revolutions marched before the first step.
    """

    controls: Controls
    state: np.ndarray
    jacobian: np.ndarray | None = None
    monodromy: Monodromy | None = None
    sensitivity: np.ndarray | None = None
    warmup: int = 2

    @staticmethod
    def of(trim: "TrimResult", warmup: int = 0) -> "TrimStart":
        """Continue from ``trim``: its controls, final state, Jacobian and transition matrices."""
        return TrimStart(trim.controls, trim.revolution.y_end, trim.jacobian, trim.monodromy,
                         trim.sensitivity, warmup)


def solve(setup: RotorSetup, config: Config, start: TrimStart | None = None,
          deadline: float | None = None) -> TrimResult:
    """Coupled propulsive trim (or fixed controls) and periodic response.

    Parameters
    ----------
    setup : RotorSetup
    config : Config
    start : TrimStart, optional
        A nearby converged trim to start from; default: :func:`initial_controls`
        with the undeflected blades (two warm-up revolutions). Its controls
        are ignored for fixed controls.
    deadline : float, optional
        ``time.monotonic()`` limit.

    Raises
    ------
    TimeLimitExceeded, Diverged
        From the response.
    """
    num = config.numerics
    nb = setup.n_blades
    fixed = config.trim.mode == "fixed-controls"
    controls = start.controls if start is not None and not fixed else initial_controls(config)
    y = start.state if start is not None else initial_state(setup, config.flight.CW, controls)
    history = TrimHistory()
    jac = sens = mono = None
    if start is not None:
        jac = None if start.jacobian is None else np.array(start.jacobian)
        sens, mono = start.sensitivity, start.monodromy
    warmup = COLD_WARMUP if start is None else start.warmup
    revs = 0.0
    for _ in range(warmup):
        y = march_revolution(setup, y, controls, deadline).y_end
        revs += 1
    if mono is None:
        mono, used = monodromy(setup, y, controls, deadline)
        revs += used / nb
    newton = mono.revolution - np.eye(mono.revolution.shape[0])
    shooting = newton
    n = shooting.shape[0]
    last_dx = last_res = last_shot = None
    fallback = None
    while True:
        try:
            rev = march_revolution(setup, y, controls, deadline)
        except Diverged:
            if fallback is None:
                raise
            # the shooting step overshot: march on from the last revolution's end
            y, fallback, shooting, last_shot = fallback, None, newton, None
            continue
        revs += 1
        loads = mean_aero_hub_loads(setup, rev)
        res = equilibrium_residual(config, controls, loads)
        per = periodicity_error(setup, rev)
        history.controls.append(controls)
        history.residual.append(float(np.abs(res).max()))
        history.periodicity.append(per)
        worse = last_shot is not None and per > 3.0 * last_shot[2]
        if last_shot is not None and not worse:
            # Broyden's update of the shooting Jacobian from two revolutions at the same controls
            dz = rev.y_start[:n] - last_shot[0][:n]
            df = (rev.y_end[:n] - rev.y_start[:n]) - (last_shot[1][:n] - last_shot[0][:n])
            if dz @ dz > 0.0:
                shooting = shooting + np.outer(df - shooting @ dz, dz) / (dz @ dz)
        trimmed = fixed or np.abs(res).max() < num.trim_tol
        if trimmed and per < num.periodicity_tol:
            return TrimResult(True, controls, res, per, rev, history, revs, "", jac, mono, sens)
        if revs >= num.max_revolutions:
            what = "periodic response" if trimmed else "trim"
            return TrimResult(False, controls, res, per, rev, history, revs,
                              f"no {what} within {num.max_revolutions} revolutions "
                              f"(residual {np.abs(res).max():.2e}, periodicity {per:.2e})", jac,
                              mono, sens)
        if worse:
            # the shooting step made the response less periodic: march on plainly once
            shooting, last_shot, fallback = newton, None, None
            y = rev.y_end
            continue
        y = shoot(shooting, rev.y_start, rev.y_end)
        fallback = rev.y_end
        last_shot = (rev.y_start, rev.y_end, per)
        settle = max(SETTLE, SETTLE_RATIO * float(np.abs(res).max()))
        if fixed or np.abs(res).max() < num.trim_tol or per > settle:
            continue
        if last_dx is not None and np.abs(res).max() > np.abs(last_res).max():
            # the step made it worse: go back half-way and linearize there
            controls = Controls.from_array(controls.as_array() - 0.5 * last_dx)
            if sens is not None:
                y[:n] -= 0.5 * sens @ last_dx
            last_dx, jac, last_shot = None, None, None
            continue
        if jac is None:
            jac, sens, used = settled_jacobian(setup, config, y, mono, controls, deadline)
            revs += used / nb
        elif last_dx is not None and np.abs(last_dx).max() < BROYDEN_MAX_STEP:
            # Broyden's update from two settled residuals (not across a large,
            # nonlinear first step)
            jac = jac + np.outer(res - last_res - jac @ last_dx, last_dx) / (last_dx @ last_dx)
        try:
            dx = -np.linalg.solve(jac, res)
        except np.linalg.LinAlgError:
            return TrimResult(False, controls, res, per, rev, history, revs,
                              "singular trim Jacobian", jac, mono, sens)
        big = np.abs(dx).max()
        limit = MAX_STEP if start is None else MAX_STEP_WARM
        if big > limit:
            dx *= limit / big
        last_dx, last_res, last_shot = dx, res, None
        controls = Controls.from_array(controls.as_array() + dx)
        if sens is not None:
            # the periodic response moves with the controls
            y[:n] += sens @ dx
