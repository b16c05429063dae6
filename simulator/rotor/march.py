"""Time marching of the rotor response and its periodicity.

:func:`march_revolution` integrates one revolution with fixed controls (one
compiled call, :func:`simulator.rotor.kernels.march`, whatever the inflow
model) and returns a :class:`Revolution`: the state at its start and end and
the section quantities of every blade at every azimuth step, among them
what a wake model needs (:func:`bound_circulation`).

With identical blades the periodic response repeats after one blade passage
with the blades renumbered (:func:`relabel`, :func:`march_passage`): the
transition matrices of the modal states are taken over a passage
(:func:`monodromy`), and the slow modes are brought to their periodic
response by Newton shooting over whole revolutions (:func:`shoot`);
:func:`periodicity_error` measures how far a revolution is from periodic.
"""

import math
import time
import weakref
from dataclasses import dataclass

import numba
import numpy as np

from simulator.rotor import kernels
from simulator.rotor.kernels import SectionHistory
from simulator.rotor.setup import Controls, RotorSetup, pitch_inputs


class TimeLimitExceeded(RuntimeError):
    """The wall-time limit of one evaluation was reached while marching."""


class Diverged(RuntimeError):
    """The blade response grew without bound (or became NaN)."""


@dataclass(frozen=True)
class Revolution:
    """One revolution of the response, sampled at the azimuth steps.

    Attributes
    ----------
    psi : (n,) array
        Azimuth of blade 1 at the steps, rad (from 0).
    sections : SectionHistory
        The section quantities of every blade at every step
        (:class:`simulator.rotor.kernels.SectionHistory`: (n, n_b, n_a)
        arrays, q and q' (n, n_b, n_m)).
    y_start, y_end : (n_y,) array
        The state at the start and at the end of the revolution.
    """

    psi: np.ndarray
    sections: SectionHistory
    y_start: np.ndarray
    y_end: np.ndarray

    @property
    def q(self) -> np.ndarray:
        """Modal coordinates at the steps, (n, n_b, n_m)."""
        return self.sections.q

    @property
    def p(self) -> np.ndarray:
        """Their rates d q / d psi, (n, n_b, n_m)."""
        return self.sections.p

    def field(self, name: str) -> np.ndarray:
        """A copy of the section quantity ``name`` over the revolution (n, n_b, n_a)."""
        return getattr(self.sections, name).copy()


def march_revolution(setup: RotorSetup, y0: np.ndarray, controls: Controls,
                     deadline: float | None = None) -> Revolution:
    """Integrate one rotor revolution from state ``y0`` with fixed ``controls``.

    Raises
    ------
    TimeLimitExceeded
        When ``time.monotonic()`` has passed ``deadline`` before the revolution.
    Diverged
        When the state becomes non-finite or too large.
    """
    if deadline is not None and time.monotonic() > deadline:
        raise TimeLimitExceeded("time limit reached while marching the response")
    n = setup.steps_per_rev
    y0 = np.ascontiguousarray(y0, dtype=float)
    y, record = _march(setup, y0, n, controls)
    return Revolution(psi=np.arange(n) * (2.0 * math.pi / n), sections=record, y_start=y0,
                      y_end=y)


def compile_march(setup: RotorSetup) -> float:
    """Compile the march kernel (or load it from the cache) for this process; seconds spent.

    Its types do not depend on the design or the configuration, so one call
    per process suffices (0 s after it). An evaluation calls this before its
    time limit starts: the limit is for the analysis, not for compiling it.
    """
    if kernels.march.signatures:
        return 0.0
    t0 = time.monotonic()
    kernels.march(np.zeros(setup.layout.size), 0, setup.steps_per_rev, setup.substeps,
                  setup.kernel, pitch_inputs(setup, Controls(0.0, 0.0, 0.0, 0.0)),
                  setup.inflow_kernel, setup.layout)
    return time.monotonic() - t0


def bound_circulation(setup: RotorSetup, rev: Revolution) -> np.ndarray:
    """Bound circulation Gamma = L' / (rho V) of every blade at every step, (n, n_b, n_a), m^2/s.

    L' is the section's aerodynamic lift per span (normal to the local
    velocity V, flap increment and apparent mass included); Gamma = 0 where
    V = 0.
    """
    V = rev.sections.velocity
    with np.errstate(invalid="ignore", divide="ignore"):
        gamma = rev.sections.lift / (setup.rho * V)
    return np.where(V > 0.0, gamma, 0.0)


def relabel(setup: RotorSetup, y: np.ndarray) -> np.ndarray:
    """The state after one blade passage seen from the next blade: blade b becomes b + 1.

    After 2 pi / N_b, blade b stands where blade b + 1 stood; with the
    blades renumbered the state is again one at psi = 0, and a response that
    is periodic with identical blades repeats it exactly.
    """
    L = setup.layout
    nb, nm = L.n_blades, L.n_modes
    out = y.copy()
    out[L.q:L.p] = np.roll(y[L.q:L.p].reshape(nb, nm), 1, axis=0).ravel()
    out[L.p:L.aero] = np.roll(y[L.p:L.aero].reshape(nb, nm), 1, axis=0).ravel()
    out[L.aero:L.inflow] = np.roll(y[L.aero:L.inflow].reshape(nb, L.n_stations, L.n_aero), 1,
                                   axis=0).ravel()
    return out


def march_passage(setup: RotorSetup, y0: np.ndarray, controls: Controls,
                  deadline: float | None = None) -> Revolution:
    """One blade passage (2 pi / N_b) from ``y0``; ``y_end`` is relabelled (:func:`relabel`).

    The returned record covers the passage's steps for every blade; its
    mean hub loads summed over the blades are those of a whole periodic
    revolution.
    """
    if deadline is not None and time.monotonic() > deadline:
        raise TimeLimitExceeded("time limit reached while marching the response")
    n = setup.steps_per_rev
    m = n // setup.n_blades
    y0 = np.ascontiguousarray(y0, dtype=float)
    y, record = _march(setup, y0, m, controls)
    return Revolution(psi=np.arange(m) * (2.0 * math.pi / n), sections=record, y_start=y0,
                      y_end=relabel(setup, y))


def _modal_indices(setup: RotorSetup) -> np.ndarray:
    """Indices of each blade's modal coordinates q, q' in the state vector, (n_b, 2 n_m)."""
    L = setup.layout
    nm = L.n_modes
    return np.array([[L.q + b * nm + k for k in range(nm)] + [L.p + b * nm + k for k in range(nm)]
                     for b in range(L.n_blades)], dtype=int)


@dataclass(frozen=True)
class Monodromy:
    """Transition matrices of the modal states q, q' of all blades (n_z = 2 n_b n_m).

    Attributes
    ----------
    passage : (n_z, n_z) array
        d z_end / d z_start over one blade passage, blades relabelled.
    revolution : (n_z, n_z) array
        The same over one revolution: ``passage`` to the power N_b.
    """

    passage: np.ndarray
    revolution: np.ndarray


def monodromy(setup: RotorSetup, y: np.ndarray, controls: Controls,
              deadline: float | None = None) -> tuple[Monodromy, int]:
    """The :class:`Monodromy` at state ``y`` by finite differences, and the passages marched.

    The lag modes have about 1 % structural-plus-aerodynamic damping and
    the first flap mode decays by a factor of about 2.6 per revolution, so
    their transients take tens of revolutions to die out by marching alone;
    Newton shooting on every modal coordinate (:func:`shoot`) removes them
    in a few. Each coordinate k of the blade modal states is perturbed on
    all blades together and one blade passage is marched: blade b's response
    gives column k of blade b's block (the blades couple only through the
    inflow, which is left to the marching). The revolution's matrix is the
    passage's to the power N_b (the passage map is the same map each
    passage on the periodic response): 2 n_m + 1 passages, 3.75 revolutions
    for the 7 integrated modes of 4 blades, against 2 n_b n_m revolutions
    for the revolution's matrix column by column.
    """
    idx = _modal_indices(setup)
    nb, n2 = idx.shape
    L = setup.layout
    base = march_passage(setup, y, controls, deadline).y_end
    passage = np.zeros((L.aero, L.aero))
    scale = max(float(np.abs(y[idx]).max()), 1e-6)
    for k in range(n2):
        eps = 1e-3 * max(float(np.abs(y[idx[:, k]]).max()), 1e-3 * scale)
        yp = y.copy()
        yp[idx[:, k]] += eps
        d = (march_passage(setup, yp, controls, deadline).y_end - base) / eps
        for b in range(nb):
            after = idx[(b + 1) % nb]
            passage[after, idx[b, k]] = d[after]
    return Monodromy(passage, np.linalg.matrix_power(passage, nb)), n2 + 1


def shoot(jacobian: np.ndarray, y_start: np.ndarray, y_end: np.ndarray) -> np.ndarray:
    """Newton step of periodic shooting on the modal states after one revolution.

    z_new = z_start - J^-1 (z_end - z_start) with J the Jacobian of
    z_end - z_start (``jacobian``, Monodromy.revolution - I, possibly
    Broyden-updated); the other states left at ``y_end``. The fixed point
    is the periodic response (z_end = z_start leaves it unchanged).
    """
    n = jacobian.shape[0]
    out = y_end.copy()
    out[:n] = y_start[:n] - np.linalg.solve(jacobian, y_end[:n] - y_start[:n])
    return out


def periodicity_error(setup: RotorSetup, rev: Revolution) -> float:
    """Change of the blade modal states over one revolution, relative to their size.

    max |y_end - y_start| over q and q', divided by max |q|, |q'| over the
    revolution (the modal coordinates of one blade are compared with
    themselves one revolution later).
    """
    L = setup.layout
    scale = max(float(np.abs(rev.q).max()), float(np.abs(rev.p).max()), 1e-12)
    return float(np.abs(rev.y_end[L.q:L.aero] - rev.y_start[L.q:L.aero]).max()) / scale


#: the compiled march of each live setup by the kind of its state array
#: (:func:`_compiled_march`; an entry goes with its setup)
_COMPILED: dict[int, dict] = {}


def _compiled_march(setup: RotorSetup, args: tuple):
    """The compiled march for the types of ``args`` (the dispatcher if there is none yet).

    Numba's dispatcher types every argument of every call, and the setup's
    records hold some fifty arrays: 0.45 ms a call, a tenth of a blade
    passage's march. Their types do not change for one setup (the controls
    are always floats, :func:`simulator.rotor.setup.pitch_inputs`), so the
    compiled overload is looked up once per setup and kind of state array
    and called directly.
    """
    y0 = args[0]
    key = (y0.dtype, y0.ndim, y0.flags.c_contiguous, y0.flags.writeable)
    entries = _COMPILED.get(id(setup))
    if entries is None:
        entries = _COMPILED[id(setup)] = {}
        weakref.finalize(setup, _COMPILED.pop, id(setup), None)
    entry = entries.get(key)
    if entry is None:
        signature = tuple(numba.typeof(a) for a in args)
        compiled = kernels.march.overloads.get(signature)
        if compiled is None:  # not compiled for these types yet: the dispatcher compiles it
            return kernels.march
        entry = entries[key] = compiled.entry_point
    return entry


def _march(setup, y0: np.ndarray, steps: int, controls) -> tuple[np.ndarray, np.ndarray]:
    """``steps`` azimuth steps of the compiled march from ``y0``: the end state and the
    recorded sections; :class:`Diverged` if the response blew up on the way."""
    args = (y0, steps, setup.steps_per_rev, setup.substeps, setup.kernel,
            pitch_inputs(setup, controls), setup.inflow_kernel, setup.layout)
    y, record, done = _compiled_march(setup, args)(*args)
    if done < steps:
        raise Diverged("the response diverged")
    return y, record
