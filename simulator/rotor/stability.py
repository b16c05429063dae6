"""Aeroelastic stability of the blade in hover (paper section II.E, Eq. 8).

Following the paper's procedure:

1. the nonlinear static equilibrium of the blade in hover is found for the
   collective that gives C_T = C_W, with uniform (momentum) inflow
   lambda = sqrt(C_T / 2);
2. the equations of motion (the retained normal modes of
   :mod:`simulator.structure.modes`, Coriolis flap-lag and lag-axial coupling about the
   equilibrium deflection, and the attached-flow aerodynamic states of
   :mod:`simulator.aero.section`) are linearized about it, numerically;
3. the eigenvalues lambda_k = zeta_k + i omega_k of the first-order system
   (per rev) give the stability; Eq. 8 requires zeta_k + zeta_min <= 0 for
   every structural mode (zeta_min = ``constraints.damping_margin``).

Structural damping (0.5 % on the 2nd lag mode, paper sec. IV.A) is in
:attr:`simulator.structure.modes.ModalModel.damping`. The inflow is frozen in the
perturbations (no dynamic inflow in hover stability, as in the paper's
uniform-inflow analysis).

Kinematics of a blade section at radius x (rotating frame, y towards the
leading edge, z up): U_T = Omega x + dv/dt, U_P = lambda Omega R + dw/dt,
pitch theta = theta_0 + theta_tw(x) + phi, angle of attack
alpha = theta - atan(U_P / U_T). Loads per length: f_z = L cos(phi_i) -
D sin(phi_i), f_y = -(L sin(phi_i) + D cos(phi_i)), and the moment about the
elastic axis m_x = M_c/4 + e_ac f_z, e_ac the quarter chord ahead of the
elastic axis.

Coriolis forces (Hodges & Dowell 1974; Johnson, *Helicopter Theory*, 1980,
sec. 9.4 for the rigid-blade form 2 beta_0 beta'): the radial
foreshortening u_f = -1/2 integral w'^2 of a flapped blade gives the lag force
f_y = 2 m Omega integral_0^x w' dw'/dt and its reaction on flap; elastic
axial motion gives f_y = -2 m Omega du/dt, f_x = 2 m Omega dv/dt.

The classical check: a rigid flapping blade has the flap eigenvalue real part
-gamma/16 per rev (Johnson 1980, sec. 5.9), gamma the Lock number.
"""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment, root

from simulator.aero import section as section_aero
from simulator.config import Config
from simulator.structure.modes import ModalModel, blade_modes

N_STATIONS = 16  # Gauss stations over the lifting span


@dataclass(frozen=True)
class ModeDamping:
    """One structural mode's hover eigenvalue, per rev."""

    name: str
    real: float
    imag: float


@dataclass(frozen=True)
class HoverStability:
    """Result of the hover stability analysis.

    Attributes
    ----------
    collective_deg : float
        Root collective of the equilibrium (theta_0 added to the pretwist), deg.
    thrust_coefficient : float
        C_T of the equilibrium.
    inflow_ratio : float
        Uniform inflow lambda.
    tip_flap_m, tip_lag_m, tip_twist_deg : float
        Equilibrium tip deflections.
    modes : tuple of ModeDamping
        Structural modes, ascending frequency.
    converged : bool
        Whether the static equilibrium was found.
    """

    collective_deg: float
    thrust_coefficient: float
    inflow_ratio: float
    tip_flap_m: float
    tip_lag_m: float
    tip_twist_deg: float
    modes: tuple[ModeDamping, ...]
    converged: bool

    @property
    def max_real(self) -> float:
        """Largest real part over the aeroelastic (flap, lag, torsion) modes, per rev.

        The axial mode carries no aerodynamic or structural damping in this model
        and no aeroelastic coupling worth the name; it is reported, not constrained.
        """
        return max(m.real for m in self.modes if not m.name.startswith("axial"))

    @property
    def min_damping(self) -> float:
        """Smallest damping -Re(lambda) over the structural modes, per rev."""
        return -self.max_real

    def constraint(self, margin: float) -> float:
        """Eq. 8 for the least stable mode: max zeta_k + zeta_min (<= 0 feasible)."""
        return self.max_real + margin


def _integral_from_root(f: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Cumulative trapezoid integral of f (.., n_x) over x from x[0]."""
    seg = 0.5 * (f[..., 1:] + f[..., :-1]) * np.diff(x)
    return np.concatenate([np.zeros(f.shape[:-1] + (1,)), np.cumsum(seg, axis=-1)], axis=-1)


class _HoverModel:
    """Precomputed arrays of the hover equations (time in azimuth psi = Omega t)."""

    def __init__(self, config: Config, modal: ModalModel):
        rotor, flight = config.rotor, config.flight
        self.config = config
        self.modal = modal
        props = modal.properties
        R = rotor.radius
        self.omega = modal.rotor_speed
        self.nu = modal.per_rev
        self.zeta = modal.damping
        self.n = len(self.nu)
        # Gauss stations over the lifting span
        g, gw = np.polynomial.legendre.leggauss(N_STATIONS)
        a, b = max(rotor.root_cutout, props.r[0] / R) * R, R
        self.x = 0.5 * (a + b) + 0.5 * (b - a) * g
        self.dx = 0.5 * (b - a) * gw
        self.W = np.array([np.interp(self.x, modal.r, s) for s in modal.w])
        self.V = np.array([np.interp(self.x, modal.r, s) for s in modal.v])
        self.PHI = np.array([np.interp(self.x, modal.r, s) for s in modal.phi])
        self.twist = props.at("twist", self.x)
        self.arm = props.at("ac_offset", self.x)
        self.rho = flight.air_density
        self.sound = flight.speed_of_sound
        self.b = rotor.chord / 2.0
        self.unsteady = config.models.unsteady
        self.n_aero = section_aero.n_states(False, self.unsteady)
        # Coriolis tensors on the fine modal grid
        r = modal.r
        m = props.at("mass", r)
        dwdw = np.einsum("jx,lx->jlx", modal.dw, modal.dw)
        inner = _integral_from_root(dwdw, r)  # (n, n, n_r): integral_0^x w_j' w_l'
        self.A = 2.0 * np.trapezoid(m * modal.v[:, None, None, :] * inner[None], r, axis=-1)
        uv = np.einsum("kx,lx->klx", modal.u, modal.v)
        self.B = 2.0 * np.trapezoid(m * (uv - uv.transpose(1, 0, 2)), r, axis=-1)
        # constant loads (per Omega^2): precone and the propeller moment
        beta_p = np.radians(rotor.precone_deg)
        self._precone = -np.trapezoid(m * r * beta_p * modal.w, r, axis=-1)
        self._dI = props.at("mass_inertia_lag", r) - props.at("mass_inertia_flap", r)
        self._twist_r = props.at("twist", r)
        self.lam = np.sqrt(config.flight.CW / 2.0)
        self.area_norm = self.rho * np.pi * R**2 * (self.omega * R) ** 2
        self.n_blades = rotor.n_blades
        self.R = R

    def constant_load(self, theta0: float) -> np.ndarray:
        modal = self.modal
        prop = -0.5 * self._dI * np.sin(2.0 * (self._twist_r + theta0))
        return self._precone + np.trapezoid(prop * modal.phi, modal.r, axis=-1)

    def loads(self, q, p, acc, aero, theta0):
        """Generalized aerodynamic forces / Omega^2, aero state rates / Omega, thrust C_T.

        ``q``, ``p``, ``acc`` (..., n) and ``aero`` (..., n_x, n_aero): any leading
        dimensions are states evaluated together (one call of the section kernel).
        """
        Om = self.omega
        w_dot = Om * (p @ self.W)
        v_dot = Om * (p @ self.V)
        w_ddot = Om**2 * (acc @ self.W)
        v_ddot = Om**2 * (acc @ self.V)
        phi = q @ self.PHI
        phi_dot = Om * (p @ self.PHI)
        ut = Om * self.x + v_dot
        up = self.lam * Om * self.R + w_dot
        V = np.hypot(ut, up)
        inflow = np.arctan2(up, ut)
        alpha = self.twist + theta0 + phi - inflow
        alpha_dot = phi_dot - (w_ddot * ut - up * v_ddot) / V**2
        V_dot = (ut * v_ddot + up * w_ddot) / V
        xdot, cl, cd, cm = (a.reshape(aero.shape[:-1] + a.shape[1:]) for a in
                            section_aero.rates_and_loads(
            aero.reshape(V.size, self.n_aero), V.ravel(), V_dot.ravel(), alpha.ravel(),
            alpha_dot.ravel(), phi_dot.ravel(), V.ravel() / self.sound, self.b,
            dynamic_stall=False, unsteady=self.unsteady,
        ))
        qdyn = 0.5 * self.rho * V**2 * 2.0 * self.b
        L, D = qdyn * cl, qdyn * cd
        fz = L * np.cos(inflow) - D * np.sin(inflow)
        fy = -(L * np.sin(inflow) + D * np.cos(inflow))
        mx = qdyn * 2.0 * self.b * cm + self.arm * fz
        Q = ((fz * self.dx) @ self.W.T + (fy * self.dx) @ self.V.T
             + (mx * self.dx) @ self.PHI.T) / Om**2
        ct = self.n_blades * np.sum(fz * self.dx, axis=-1) / self.area_norm
        return Q, xdot / Om, ct

    def accelerations(self, q, p, aero, theta0):
        """Modal accelerations q'' (per rev^2), aero rates, C_T (two passes for alpha_dot)."""
        coriolis = (np.einsum("kjl,...j,...l->...k", self.A, q, p)
                    - np.einsum("mjk,...j,...m->...k", self.A, q, p) + p @ self.B.T)
        base = -self.nu**2 * q - 2.0 * self.zeta * self.nu * p + coriolis
        base = base + self.constant_load(theta0)
        acc = np.zeros(np.shape(q))
        for _ in range(2):
            Q, aero_rate, ct = self.loads(q, p, acc, aero, theta0)
            acc = base + Q
        return acc, aero_rate, ct

    def rates(self, state, theta0):
        """d state / d psi of ``state`` (..., n_state): leading dimensions evaluated together."""
        n = self.n
        q, p = state[..., :n], state[..., n:2 * n]
        aero = state[..., 2 * n:].reshape(state.shape[:-1] + (len(self.x), self.n_aero))
        acc, aero_rate, _ = self.accelerations(q, p, aero, theta0)
        return np.concatenate([p, acc, aero_rate.reshape(state.shape[:-1] + (-1,))], axis=-1)

    def equilibrium(self, q, theta0):
        """Aerodynamic states in equilibrium with the static deflection q."""
        phi = q @ self.PHI
        ut = self.omega * self.x
        up = self.lam * self.omega * self.R
        alpha = self.twist + theta0 + phi - np.arctan2(up, ut)
        V = np.hypot(ut, up)
        return section_aero.equilibrium_states(alpha, V, V / self.sound, self.b,
                                               dynamic_stall=False, unsteady=self.unsteady)


def _structural_modes(eigval, eigvec, modal: ModalModel, h: "_HoverModel"):
    """Name the structural eigenvalues after the normal mode that dominates each.

    An eigenvector is structural when its modal displacement and velocity
    (weighted by nu and 1) outweigh its aerodynamic states (m/s, over Omega R);
    oscillatory roots (one of each conjugate pair) and any root with a positive
    real part are kept. Names are assigned one-to-one by the largest modal
    participation (a linear assignment), so that strongly coupled roots keep
    distinct names.
    """
    n = h.n
    struct = np.abs(eigvec[:n]) ** 2 * h.nu[:, None] ** 2 + np.abs(eigvec[n:2 * n]) ** 2
    aero = np.linalg.norm(eigvec[2 * n:], axis=0) / (h.omega * h.R)
    keep = [k for k in range(eigval.size)
            if np.sqrt(struct[:, k].sum()) > aero[k]
            and (eigval[k].imag > 1e-6 or (eigval[k].real > 0 and abs(eigval[k].imag) <= 1e-6))]
    share = struct[:, keep] / struct[:, keep].sum(axis=0)
    rows, cols = linear_sum_assignment(-share.T)
    named = {keep[r]: c for r, c in zip(rows, cols, strict=True)}
    out = []
    for k in keep:
        j = named.get(k, int(np.argmax(struct[:, k])))
        name = f"{modal.kind[j]} {modal.index[j]}" + ("" if k in named else " (coupled)")
        out.append(ModeDamping(name, float(eigval[k].real), float(eigval[k].imag)))
    return tuple(sorted(out, key=lambda m: m.imag))


def hover_stability(config: Config, design: dict, modal: ModalModel | None = None
                    ) -> HoverStability:
    """Hover aeroelastic stability of ``design`` at the trim collective for C_T = C_W.

    Parameters
    ----------
    config : Config
        Simulator configuration (rotor, blade, flight C_W and air, models.unsteady).
    design : dict
        Complete design vector.
    modal : ModalModel, optional
        The blade's modes if already computed.
    """
    modal = modal if modal is not None else blade_modes(config, design)
    h = _HoverModel(config, modal)
    n = h.n
    target = config.flight.CW
    sigma = config.rotor.solidity
    theta_guess = 6.0 * target / (sigma * 5.7) + 1.5 * h.lam - np.interp(0.75 * h.R, h.x, h.twist)

    def residual(z):
        q, theta0 = z[:n], z[n]
        aero = h.equilibrium(q, theta0)
        acc, _, ct = h.accelerations(q, np.zeros(n), aero, theta0)
        return np.concatenate([acc, [(ct - target) / target]])

    sol = root(residual, np.concatenate([np.zeros(n), [theta_guess]]), method="hybr")
    q0, theta0 = sol.x[:n], float(sol.x[n])
    x0 = np.concatenate([q0, np.zeros(n), h.equilibrium(q0, theta0).ravel()])
    scale = np.concatenate([np.full(2 * n, 1e-4), np.full(x0.size - 2 * n, 1e-3)])
    # central differences, every perturbed state in one evaluation
    steps = np.diag(scale)
    jac = ((h.rates(x0 + steps, theta0) - h.rates(x0 - steps, theta0)) / (2 * scale[:, None])).T
    eigval, eigvec = np.linalg.eig(jac)
    modes = _structural_modes(eigval, eigvec, modal, h)
    ct = h.accelerations(q0, np.zeros(n), h.equilibrium(q0, theta0), theta0)[2]
    return HoverStability(
        collective_deg=float(np.degrees(theta0)),
        thrust_coefficient=float(ct),
        inflow_ratio=float(h.lam),
        tip_flap_m=float(q0 @ modal.w[:, -1]),
        tip_lag_m=float(q0 @ modal.v[:, -1]),
        tip_twist_deg=float(np.degrees(q0 @ modal.phi[:, -1])),
        modes=modes,
        converged=bool(sol.success),
    )
