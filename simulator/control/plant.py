"""Active control of the trailing-edge flap on the rotor: the HHC plant and its loop.

The relaxed adaptive HHC of :mod:`simulator.control.hhc` (paper sec. III.C) closed on
the trimmed aeroelastic response: the plant u -> z deflects the flap by the
harmonics u (Eq. 13, rad; :func:`simulator.rotor.setup.with_flap`), re-trims the
helicopter from the previous plant call's trim (controls, periodic state and
trim Jacobian) and returns

    z = [F_x, F_y, F_z, M_x, M_y, M_z N_b/rev cos and sin components / J_V0,
         J_P / J_P0]                                                (Eq. 17)

with the hub loads non-dimensional as in J_V (forces / m0 Omega^2 R^2,
moments / m0 Omega^2 R^3) and J_P the power coefficient. Normalization: the
vibration block is divided by the uncontrolled J_V0 and the power by the
uncontrolled J_P0 (both of the blade with its undeflected flap), so that
both blocks are of order one and W_alpha weighs comparable quantities;
Q = diag(W_alpha I_12, (1 - W_alpha)) (Eq. 18, unit diagonals of Q_VR and
Q_PR as in the paper's sec. IV.C). z^T Q z is then
W_alpha sum (N_b/rev component)^2 / J_V0^2 + (1 - W_alpha) (J_P / J_P0)^2.

The transfer matrix T is identified on each design, by perturbing each
harmonic by a quarter of the deflection limit about its uncontrolled trim
(eight re-trimmed responses), then corrected by the adaptive secant updates of
:func:`simulator.control.hhc.relaxed_hhc`; it does not depend on W_alpha. The
baseline blade's identification (:func:`identify`, once per process and
configuration) supplies the sensitivities of the periodic state and of the
trim controls to u, which warm-start every plant call.
"""

import math
from dataclasses import dataclass

import numpy as np

from simulator.aero.flap import hinge_moment, theodorsen_constants
from simulator.config import Config
from simulator.control.hhc import HHCResult, identify_transfer, relaxed_hhc
from simulator.rotor.hub_loads import HubLoads, hub_loads
from simulator.rotor.kernels import flap_kinematics
from simulator.rotor.march import Diverged
from simulator.rotor.setup import Controls, RotorSetup, with_flap
from simulator.rotor.trim import TrimResult, TrimStart, solve
from simulator.structure.blade import M0


@dataclass(frozen=True)
class ControlSpec:
    """Active control request for :func:`simulator.evaluate`.

    Attributes
    ----------
    mode : str
        ``"hhc"`` (relaxed adaptive HHC of the trailing-edge flap).
    w_alpha : float or None
        Vibration weight W_alpha in [0, 1] (Eq. 18); None takes the design
        vector's ``w_alpha`` if present, else ``[control] w_alpha``.
    """

    mode: str = "hhc"
    w_alpha: float | None = None


@dataclass(frozen=True)
class ControlledPoint:
    """The response at one flap control u: the setup with the flap, its trim and hub loads."""

    u: np.ndarray
    setup: RotorSetup
    trim: TrimResult
    hub: HubLoads


#: Size of :func:`physical_output`: cos and sin of six hub loads, and C_P.
N_OUTPUTS = 13
#: Standard deviation of each normalized plant output of a response trimmed
#: to the default tolerances about the exact periodic trimmed one, taken as
#: two standard deviations of 0.5 % of J_V0: the band of
#: tests/simulator/test_golden.py, measured on the former baseline blade
#: (each N_b/rev load 0.46 % of J_V, J_P 0.37 %; with HHC the controlled J_V
#: 0.24 % of the uncontrolled); some designs of docs/structure.md scatter
#: more (N_b/rev loads up to 1.6 % of J_V).
OUTPUT_NOISE = 0.0025
#: The plant calls of a design's loop (its identification of T and its
#: steps) meet this fraction of the trim and periodicity tolerances (their
#: outputs scatter by about as much less): near the optimum the steps change
#: J_ACF by less than the noise of responses trimmed to the tolerances
#: themselves, and a T identified at the tolerances themselves (steps a
#: hundred times that noise) led the loop of the baseline blade of
#: docs/structure.md to another point of the flat optimum, 4 % above the
#: recorded controlled J_V after the same eight steps (and the baseline's
#: sensitivities of :func:`identify` at the tolerances themselves, which
#: only warm-start the plant calls, moved it by 1 %).
LOOP_TOLERANCE = 0.1


def physical_output(setup: RotorSetup, hub: HubLoads, config: Config) -> np.ndarray:
    """[N_b/rev cos, sin of the six hub loads (J_V units), C_P], (13,).

    Cosine and sine components of the N_b/rev harmonic of the hub-fixed
    loads, f = sum c cos(N_b psi) + s sin(N_b psi), so that the amplitude of
    load i is hypot(c_i, s_i) (the ``hub_loads_nbrev`` value).
    """
    n, nb = hub.psi.size, setup.n_blades
    Om, R = setup.omega, setup.radius
    scale = np.array([M0 * Om**2 * R**2] * 3 + [M0 * Om**2 * R**3] * 3)
    x = np.fft.rfft(hub.fixed, axis=0)[nb] / n
    comps = np.concatenate([2.0 * x.real / scale, -2.0 * x.imag / scale])
    rho, tip = config.flight.air_density, config.rotor.omega * R
    cp = hub.power_W / (rho * math.pi * R**2 * tip**3)
    return np.concatenate([comps, [cp]])


def hinge_moment_amplitude(point: ControlledPoint, config: Config) -> float:
    """Largest |hinge moment| of the flap over the revolution, N m (blade 1).

    H = sum over the flap strips of C_H 1/2 rho V^2 c^2 dr
    (:func:`simulator.aero.flap.hinge_moment`), with the quasi-steady
    effective angle alpha + (T10 / pi) delta (the circulatory lag of alpha_E
    is not applied in this post-processing).
    """
    s, rev = point.setup, point.trim.revolution
    cover = s.flap_coverage
    on = cover > 0.0
    motion = np.zeros((3, rev.psi.size))
    flap_kinematics(point.u, s.flap_harmonics, s.omega, rev.psi, motion)
    delta, d_dot, d_ddot = motion
    mach = rev.field("mach")[:, 0, on]
    alpha = rev.field("alpha")[:, 0, on]
    V = mach * s.sound_speed
    d = cover[on] * delta[:, None]
    t10 = theodorsen_constants(s.flap_chord_ratio)[7]
    ch = hinge_moment(alpha + t10 / math.pi * d, d, cover[on] * d_dot[:, None],
                      cover[on] * d_ddot[:, None], V, 0.5 * s.chord, mach, s.flap_chord_ratio)
    q = 0.5 * config.flight.air_density * V**2 * s.chord**2
    return float(np.abs((ch * q) @ (s.dr_a[on] * s.radius)).max())


def weights(w_alpha: float) -> np.ndarray:
    """Q = diag(W_alpha I_12, 1 - W_alpha) (Eq. 18)."""
    return np.diag(np.concatenate([np.full(12, w_alpha), [1.0 - w_alpha]]))


@dataclass(frozen=True)
class Transfer:
    """The identified plant about u = 0 (physical units, per rad of each harmonic).

    Attributes
    ----------
    T : array (13, n_u)
        d z / d u of :func:`physical_output`.
    state : array (n_y, n_u)
        d y / d u of the periodic response state at psi = 0.
    controls : array (6, n_u)
        d (trim controls) / d u, rad per rad.
    """

    T: np.ndarray
    state: np.ndarray
    controls: np.ndarray


class _Plant:
    """u -> physical output, each call re-trimmed from the nearest converged call's trim.

    Each call starts from the converged call (the uncontrolled trim first)
    nearest in u, the first of equally near ones, so that the identification's
    steps of one harmonic each start from u = 0. With ``sensitivity`` (a
    :class:`Transfer`) its controls and periodic state are moved linearly by
    the change of u, so that the response has less of a transient to settle;
    every converged call corrects the sensitivities by Broyden's update
    (:meth:`_secant`). The calls are deterministic for a given sequence of u.
    """

    def __init__(self, setup: RotorSetup, config: Config, trim: TrimResult,
                 deadline: float | None, sensitivity: Transfer | None = None,
                 tolerance: float = 1.0):
        self.setup, self.config, self.deadline = setup, config, deadline
        self.trim_config = _tolerances(config, tolerance)
        self.sensitivity = sensitivity
        self.converged = [(np.zeros(2 * len(config.flap.harmonics)), trim)]
        self.points: list[ControlledPoint] = []

    def __call__(self, u: np.ndarray) -> np.ndarray:
        u = np.array(u, dtype=float)
        s = with_flap(self.setup, u)
        # from the converged call nearest in u (the first of equals)
        last_u, t = min(self.converged, key=lambda p: float(np.sum((u - p[0]) ** 2)))
        controls, y0 = t.controls, t.revolution.y_end
        du = u - last_u
        if self.sensitivity is not None:
            controls = Controls.from_array(controls.as_array() + self.sensitivity.controls @ du)
            y0 = y0 + self.sensitivity.state @ du
        try:
            trim = solve(s, self.trim_config, TrimStart(controls, y0, t.jacobian, t.monodromy,
                                                   t.sensitivity, warmup=0),
                         deadline=self.deadline)
        except Diverged:  # no output at this control; the loop keeps its best point
            return np.full(N_OUTPUTS, np.nan)
        hub = hub_loads(s, trim.revolution, trim.controls)
        if trim.converged:
            if self.sensitivity is not None and du @ du > 0.0:
                self._secant(du, t, trim)
            self.converged.append((u, trim))
        self.points.append(ControlledPoint(u, s, trim, hub))
        return physical_output(s, hub, self.config)


    def _secant(self, du: np.ndarray, before: TrimResult, after: TrimResult) -> None:
        """Broyden's update of the state and control sensitivities from two converged calls.

        The sensitivities that warm-start the calls are the baseline blade's;
        each converged call corrects them along its step towards this blade's
        own, so that later calls start nearer their periodic response.
        """
        s = self.sensitivity
        dy = after.revolution.y_end - before.revolution.y_end
        dc = after.controls.as_array() - before.controls.as_array()
        n = du @ du
        self.sensitivity = Transfer(s.T, s.state + np.outer(dy - s.state @ du, du) / n,
                                    s.controls + np.outer(dc - s.controls @ du, du) / n)


def _tolerances(config: Config, fraction: float) -> Config:
    """``config`` with its trim and periodicity tolerances multiplied by ``fraction``."""
    num = config.numerics
    return config.model_copy(update={"numerics": num.model_copy(update={
        "trim_tol": fraction * num.trim_tol, "periodicity_tol": fraction * num.periodicity_tol})})


def limit_rad(config: Config) -> float:
    """The flap deflection limit, rad."""
    return math.radians(config.flap.max_deflection_deg)


def identify(setup: RotorSetup, config: Config, trim: TrimResult,
             deadline: float | None = None) -> Transfer:
    """The plant's sensitivities about u = 0 by one-sided perturbation.

    ``setup`` carries the undeflected flap and ``trim`` is its converged
    trim; each column is a re-trimmed response, from that trim, with one
    harmonic at a quarter of the deflection limit.
    """
    z0 = physical_output(setup, hub_loads(setup, trim.revolution, trim.controls), config)
    n = 2 * len(config.flap.harmonics)
    step = limit_rad(config) / 4.0
    plants = []

    def plant(u):
        plants.append(_Plant(setup, config, trim, deadline, tolerance=LOOP_TOLERANCE))
        return plants[-1](u)

    T = identify_transfer(plant, np.zeros(n), z0, step)
    ends = [p.points[0].trim for p in plants]
    state = np.column_stack([(e.revolution.y_end - trim.revolution.y_end) / step for e in ends])
    ctrl = np.column_stack([(e.controls.as_array() - trim.controls.as_array()) / step
                            for e in ends])
    return Transfer(T, state, ctrl)


def run_hhc(setup: RotorSetup, config: Config, trim: TrimResult, w_alpha: float,
            transfer: Transfer | None, deadline: float | None = None
            ) -> tuple[HHCResult, ControlledPoint]:
    """Close the HHC loop on the trimmed response of one design.

    Parameters
    ----------
    setup : RotorSetup
        The design's setup with the undeflected flap.
    config : Config
        Configuration (``[flap]`` limit and harmonics, ``[control]``).
    trim : TrimResult
        Converged trim at u = 0 (the uncontrolled point).
    w_alpha : float
        W_alpha of Eq. 18.
    transfer : Transfer or None
        The trim sensitivities that warm-start each plant call
        (:func:`identify`, normally the baseline's); None starts each call
        from the previous trim. T itself is always identified on this
        design: the baseline's T steers other blades the wrong way (measured
        on a quick study: 11 of 16 controlled evaluations of other blades
        stopped at u = 0 after one step that raised J_ACF).
    deadline : float, optional
        ``time.monotonic()`` limit.

    Returns
    -------
    HHCResult
        The loop's outcome in the normalized outputs (module docstring).
    ControlledPoint
        The response at the best control.
    """
    hub0 = hub_loads(setup, trim.revolution, trim.controls)
    z0 = physical_output(setup, hub0, config)
    norm = np.concatenate([np.full(12, 1.0 / hub0.J_V), [1.0 / z0[-1]]])
    plant = _Plant(setup, config, trim, deadline, transfer, tolerance=LOOP_TOLERANCE)
    start = ControlledPoint(np.zeros(2 * len(config.flap.harmonics)), setup, trim, hub0)
    c = config.control
    result = relaxed_hhc(
        lambda u: norm * plant(u), weights(w_alpha), config.flap.harmonics, limit_rad(config),
        relaxation=c.relaxation, max_iterations=c.max_iterations,
        z_uncontrolled=norm * z0, noise=LOOP_TOLERANCE * OUTPUT_NOISE,
    )
    best = start
    for p in plant.points:
        if np.array_equal(p.u, result.u):
            best = p
    return result, best
