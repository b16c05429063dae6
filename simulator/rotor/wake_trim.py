"""The free-vortex wake iterated with the coupled trim: the outer wake loop.

The rotor marches with a frozen inflow table (the seam of
:mod:`simulator.inflow`); each wake update reads the bound circulation of
the last periodic revolution, relaxes the wake geometry a few sweeps,
gives a new table and continues the trim from its current controls,
state, Jacobian and transition matrices (``TrimStart.of``), a few
revolutions when the table changed little. The wake has converged when
the last relaxation sweep moved the tip-vortex markers by less than
``[free_wake] tolerance`` (RMS, /R), the table by less than
``inflow_tolerance`` and the trim converged with it (the free-wake
coupling of comprehensive codes: Johnson, *Rotorcraft Aeromechanics*,
2013, sec. 18.3; Bagai & Leishman, *J. AHS* 40(3), 1995, who relax the
geometry with the blade loads between trims).

Never a hang: at most ``max_updates`` updates, each bounded by the
evaluation's deadline (``TimeLimitExceeded`` from the response or from
the wake); a wake that does not settle gives ``converged = False`` and
the reason.

The relaxation factor ``[free_wake] relaxation`` (geometry and table) is
halved whenever the geometry change has not fallen by 10 % over the last
four updates: a design whose relaxed iteration settles into a cycle (seen
as a period-2 oscillation of the change, the fixed point unstable at the
configured factor) is damped until it converges (adaptive
under-relaxation of the fixed-point iteration; each update's factor is in
``history``).
"""

import math
import time
from dataclasses import dataclass

import numpy as np

from simulator.config import Config
from simulator.inflow.free_wake.rotor_wake import (
    WakeState,
    rotor_loading,
    to_steps,
    update,
    wake_grid,
)
from simulator.rotor.march import TimeLimitExceeded, bound_circulation
from simulator.rotor.setup import RotorSetup, with_inflow_table
from simulator.rotor.trim import TrimResult, TrimStart, solve


@dataclass(frozen=True)
class WakeTrim:
    """The trim with the free wake.

    Attributes
    ----------
    trim : TrimResult
        The last trim (with the final table).
    setup : RotorSetup
        The response with the final inflow table.
    wake : WakeState or None
        The final wake (None if no update was made).
    updates : int
        Wake updates made.
    change : float
        RMS tip-marker change of the last sweep, /R.
    inflow_change : float
        Largest change of the table at the last update, per Omega R.
    converged : bool
    reason : str
        Why not ("" when converged).
    history : list of dict
        Per update: ``change``, ``inflow_change``, ``trim_residual``,
        ``revolutions``.
    cold_restart : bool
        Started again from the momentum table after a warm start failed
        (set by the caller, :func:`simulator.evaluate`).
    """

    trim: TrimResult
    setup: RotorSetup
    wake: WakeState | None
    updates: int
    change: float
    inflow_change: float
    converged: bool
    reason: str
    history: list
    cold_restart: bool = False

    def summary(self) -> dict:
        """The ``inflow.wake`` block of the result."""
        out = {
            "converged": bool(self.converged),
            "updates": self.updates,
            "geometry_change_R": _rounded(self.change),
            "inflow_change": _rounded(self.inflow_change),
            "cold_restart": self.cold_restart,
        }
        if self.wake is not None:
            gamma = self.wake.load.gamma
            out["tip_vortex_circulation_max"] = round(float(gamma.max()), 6)
        if not self.converged:
            out["reason"] = self.reason
        return out


#: Updates over which the geometry change must fall by 10 %; else the relaxation is halved
_STALL = 4


def _rounded(x: float):
    return None if not math.isfinite(x) else float(f"{x:.4g}")


def trim_with_wake(setup: RotorSetup, config: Config, start: TrimStart | None = None,
                   wake: WakeState | None = None, deadline: float | None = None) -> WakeTrim:
    """Iterate the free wake and the coupled trim until both converge (module docstring).

    Parameters
    ----------
    setup : RotorSetup
        The response with a tabulated inflow (:func:`simulator.rotor.setup.build_setup`
        gives the free wake's starting table); ``wake``'s table replaces it
        when given.
    config : Config
    start : TrimStart, optional
        Where the first trim starts (:func:`simulator.rotor.trim.solve`).
    wake : WakeState, optional
        A converged wake to start from (the baseline's, for a deterministic
        start); None: a rigid wake from the first trim.
    deadline : float, optional
        ``time.monotonic()`` limit.

    Raises
    ------
    TimeLimitExceeded, Diverged
        From the response or the wake.
    """
    fw = config.free_wake
    grid = wake_grid(config, setup.r_a, setup.dr_a)
    steps = setup.steps_per_rev
    if wake is not None:
        setup = with_inflow_table(setup, to_steps(wake.table, steps))
    trim = solve(setup, config, start, deadline)
    history: list = []
    change = d_table = math.inf
    relaxation, since = fw.relaxation, 0
    for n in range(1, fw.max_updates + 1):
        if not trim.converged:
            return WakeTrim(trim, setup, wake, n - 1, change, d_table, False,
                            f"trim with the wake's inflow: {trim.reason}", history)
        if deadline is not None and time.monotonic() > deadline:
            raise TimeLimitExceeded("time limit reached while relaxing the wake")
        rev, c = trim.revolution, trim.controls
        load = rotor_loading(bound_circulation(setup, rev)[:, 0, :], rev.field("w")[:, 0, :],
                             setup.r_a, grid.n_psi, setup.precone, setup.omega, setup.radius,
                             setup.mu * math.cos(c.alpha_shaft), setup.mu * math.sin(c.alpha_shaft))
        wake, change = update(grid, load, wake, setup.inflow.table, relaxation,
                              fw.sweeps_per_update)
        table = to_steps(wake.table, steps)
        d_table = float(np.abs(table - setup.inflow.table).max())
        setup = with_inflow_table(setup, table)
        trim = solve(setup, config, TrimStart.of(trim), deadline)
        history.append({"change": change, "inflow_change": d_table,
                        "trim_residual": float(np.abs(trim.residuals).max()),
                        "revolutions": float(trim.revolutions), "relaxation": relaxation})
        if len(history) - since > _STALL and change > 0.9 * history[-1 - _STALL]["change"]:
            relaxation, since = 0.5 * relaxation, len(history)
        if (trim.converged and change < fw.tolerance and d_table < fw.inflow_tolerance):
            return WakeTrim(trim, setup, wake, n, change, d_table, True, "", history)
    return WakeTrim(trim, setup, wake, fw.max_updates, change, d_table, False,
                    f"the wake did not converge in {fw.max_updates} updates (geometry change "
                    f"{change:.2e} R, inflow change {d_table:.2e})", history)
