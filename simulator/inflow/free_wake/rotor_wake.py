"""The free wake of a rotor response: its grid, the loading it reads, the inflow table it gives.

Between two wake updates the rotor marches with a frozen table of induced
inflow (:class:`simulator.inflow.TabulatedInflow`, the seam of
:mod:`simulator.inflow`); at an update the wake reads blade 1's bound
circulation Gamma = L' / (rho V) and the heights of its stations (precone
and flap) over the last periodic revolution, sampled at the wake azimuths,
relaxes its tip-vortex geometry (:func:`simulator.inflow.free_wake.geometry.relax`)
and returns a new table, relaxed with the same factor and interpolated to
the response's azimuth steps with the periodic cubic of
:mod:`simulator.inflow.table`.
"""

import math
from dataclasses import dataclass

import numpy as np

from simulator.inflow.disk import momentum_inflow
from simulator.inflow.free_wake.geometry import (
    Loading,
    WakeGrid,
    blade_inflow,
    relax,
    rigid_tip_vortex,
)
from simulator.inflow.momentum import drees_gradients
from simulator.inflow.table import periodic_cubic


@dataclass(frozen=True)
class WakeState:
    """The wake between updates.

    Attributes
    ----------
    tip : (n_psi, n_tip + 1, 3) array
        Tip-vortex markers of blade 1 / R.
    table : (n_psi, n_a) array
        Induced inflow at blade 1's stations at the wake azimuths, per Omega R.
    load : Loading
        The loading that produced it.
    """

    tip: np.ndarray
    table: np.ndarray
    load: Loading


def wake_grid(config, r: np.ndarray, dr: np.ndarray) -> WakeGrid:
    """The :class:`WakeGrid` of ``config`` ([free_wake], the rotor) on the stations ``r`` (r/R)."""
    fw, rotor = config.free_wake, config.rotor
    n_psi = round(360.0 / fw.azimuth_step_deg)
    n_tip = max(1, round(fw.turns * n_psi))
    n_far = round(fw.far_wake_turns * n_psi) if n_tip >= n_psi else 0
    edges = np.concatenate([[rotor.root_cutout], rotor.root_cutout + np.cumsum(dr)])
    edges[-1] = 1.0
    R, c = rotor.radius, rotor.chord
    return WakeGrid(
        n_blades=rotor.n_blades, n_psi=n_psi, n_near=round(fw.near_wake_deg / fw.azimuth_step_deg),
        n_tip=n_tip, n_far=n_far, r=np.asarray(r, dtype=float), edges=edges,
        core0=fw.core_radius_chords * c / R, sheet_core=fw.sheet_core_chords * c / R,
        viscosity=fw.kinematic_viscosity / (rotor.omega * R**2), a_1=fw.a1,
    )


def rotor_loading(gamma: np.ndarray, w: np.ndarray, r: np.ndarray, n_psi: int, precone: float,
                  omega: float, radius: float, mu_x: float, lambda_free: float) -> Loading:
    """Blade 1's loading at the wake azimuths from a revolution of the response.

    ``gamma`` is L' / (rho V), V the magnitude of the section velocity; in
    the reverse-flow region (r + mu_x sin psi < 0, the air reaching the
    trailing edge first) the same lift needs the opposite circulation
    (Kutta-Joukowski, L' = rho V x Gamma), so its sign is turned there.

    Parameters
    ----------
    gamma : (n_steps, n_a) array
        Bound circulation, m^2/s, at the response's azimuth steps.
    w : (n_steps, n_a) array
        Flap displacement, m.
    r : (n_a,) array
        Stations r/R.
    n_psi : int
        Wake azimuths (a divisor of n_steps).
    precone : float
        rad.
    omega, radius : float
        Rotor speed (rad/s) and radius (m).
    mu_x, lambda_free : float
        Free stream in the hub frame, per Omega R.
    """
    stride = gamma.shape[0] // n_psi
    psi = 2.0 * math.pi * np.arange(n_psi) / n_psi
    reverse = r[None, :] + mu_x * np.sin(psi)[:, None] < 0.0
    g = np.where(reverse, -1.0, 1.0) * gamma[::stride] / (omega * radius**2)
    z = r[None, :] * math.sin(precone) + w[::stride] * math.cos(precone) / radius
    return Loading(np.ascontiguousarray(g), np.ascontiguousarray(z), float(mu_x),
                   float(lambda_free))


def drees_table(CT: float, mu: float, alpha_shaft: float, r: np.ndarray, n_steps: int
                ) -> np.ndarray:
    """Starting table (n_steps, n_a): Glauert's mean inflow with Drees' gradients."""
    mu_x, lam_free = mu * math.cos(alpha_shaft), mu * math.sin(alpha_shaft)
    lam_i, lam = momentum_inflow(CT, mu_x, lam_free)
    kx, ky = drees_gradients(mu_x, lam)
    psi = 2.0 * math.pi * np.arange(n_steps) / n_steps
    return lam_i * (1.0 + kx * r[None, :] * np.cos(psi)[:, None]
                    + ky * r[None, :] * np.sin(psi)[:, None])


def to_steps(table: np.ndarray, n_steps: int) -> np.ndarray:
    """A wake-azimuth table (n_psi, n_a) at the response's n_steps azimuths (periodic cubic)."""
    if table.shape[0] == n_steps:
        return table.copy()
    psi = 2.0 * math.pi * np.arange(n_steps) / n_steps
    return np.array([[periodic_cubic(table, p, i) for i in range(table.shape[1])] for p in psi])


def from_steps(table: np.ndarray, n_psi: int) -> np.ndarray:
    """A response table (n_steps, n_a) at the wake azimuths."""
    return np.ascontiguousarray(table[:: table.shape[0] // n_psi])


def update(grid: WakeGrid, load: Loading, state: WakeState | None, rotor_table: np.ndarray,
           relaxation: float, sweeps: int) -> tuple[WakeState, float]:
    """Relax the wake under ``load`` and give the new inflow; the state and the last RMS change.

    ``state`` None starts from a rigid wake at the mean of ``rotor_table``
    (the table the response marched with).
    """
    table = from_steps(rotor_table, grid.n_psi)
    tip = (rigid_tip_vortex(grid, load, table, float(table.mean())) if state is None
           else state.tip)
    change = math.inf
    for _ in range(sweeps):
        tip, change = relax(grid, load, table, tip, relaxation)
    new = blade_inflow(grid, load, table, tip)
    table = table + relaxation * (new - table)
    return WakeState(tip, table, load), change
