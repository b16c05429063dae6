"""Cheap behavior constraints, evaluated directly (no surrogate).

Paper (Glaz, Friedmann & Liu, AIAA 2008-2178) section III.A: frequency
placement of the fundamental lag, flap and torsion frequencies (Eqs. 5-6 with
the bounds of Eqs. 23-25), every retained frequency away from integer
multiples of Omega, and the autorotation constraint I_P >= 0.8 I_P0 (Eq. 7).
Every constraint is written g <= 0 feasible. Side constraints (Eqs. 19-22)
are enforced when the design vector is validated
(:func:`simulator.design.validate_design`).

Resonance (the paper names no margin): every retained mode below
``resonance_max_harmonic + 0.5`` /rev must lie at least ``resonance_margin``
from the nearest n/rev, n = 1 ... ``resonance_max_harmonic``. The default,
n up to N_b + 1 = 5 with 0.05 /rev, covers the airload harmonics that make
the N_b/rev hub loads of a four-bladed rotor ((N_b - 1), N_b, (N_b + 1)/rev)
and the low harmonics of the trim loads; the fundamental flap bound of
Eq. 24 (1.05 /rev) is the same margin at 1/rev (docs/structure.md).

:func:`cheap_constraints` takes the modes of the reference path;
:func:`cheap_constraints_batch` computes the same values for many designs at
once from :mod:`simulator.structure.fast_modal`, for the infill search.
"""

import numpy as np

from simulator.config import Config
from simulator.design import baseline_design
from simulator.structure.blade import blade_properties, rotor_polar_inertia
from simulator.structure.fast_modal import (
    design_matrix,
    modal_frequencies,
    modal_mesh,
    rotor_polar_inertia_batch,
)
from simulator.structure.modes import ModalModel

CHEAP_CONSTRAINT_NAMES: tuple[str, ...] = (
    "lag_min", "lag_max", "flap_min", "flap_max", "torsion_min", "torsion_max",
    "resonance", "autorotation",
)


def _frequency_g(fundamental: dict, per_rev: np.ndarray, config: Config) -> dict:
    """Placement and resonance constraints of rows of designs.

    Parameters
    ----------
    fundamental : dict
        "lag", "flap", "torsion" -> array (n,) of 1st-mode frequencies, /rev.
    per_rev : array (n, n_modes)
        Retained frequencies, /rev.
    """
    c = config.constraints
    g = {}
    for kind in ("lag", "flap", "torsion"):
        f = fundamental[kind]
        g[f"{kind}_min"] = 1.0 - f / getattr(c, f"{kind}_min")
        g[f"{kind}_max"] = f / getattr(c, f"{kind}_max") - 1.0
    checked = per_rev < c.resonance_max_harmonic + 0.5
    distance = np.where(checked, np.abs(per_rev - np.maximum(np.round(per_rev), 1.0)), np.inf)
    closest = distance.min(axis=1)
    if c.resonance_margin > 0:
        g["resonance"] = 1.0 - closest / c.resonance_margin
    else:
        g["resonance"] = np.full(per_rev.shape[0], -1.0)
    return g


def frequency_constraints(modal: ModalModel, config: Config) -> dict[str, float]:
    """Frequency placement (Eqs. 5-6) and resonance margins.

    Returns
    -------
    dict
        ``lag_min``, ``lag_max``, ``flap_min``, ``flap_max``, ``torsion_min``,
        ``torsion_max`` (g = 1 - w / w_L and w / w_U - 1) and ``resonance``:
        1 - d / margin for the retained frequency d /rev closest to an integer
        n/rev (n <= ``resonance_max_harmonic``; -inf when no mode is checked).
    """
    fundamental = {k: np.array([modal.frequency(k, 1)]) for k in ("lag", "flap", "torsion")}
    g = _frequency_g(fundamental, modal.per_rev[None, :], config)
    return {k: float(v[0]) for k, v in g.items()}


def ip_ratio(config: Config, design: dict) -> float:
    """I_P / I_P0: rotor polar inertia of ``design`` over that of the baseline blade."""
    n_b = config.rotor.n_blades
    ip = rotor_polar_inertia(blade_properties(config, design), n_b)
    ip0 = rotor_polar_inertia(blade_properties(config, baseline_design()), n_b)
    return ip / ip0


def cheap_constraints(modal: ModalModel, config: Config, design: dict,
                      ratio: float | None = None) -> dict[str, float]:
    """All cheap constraints of ``design``: frequencies, resonance and autorotation (Eq. 7).

    ``ratio`` is :func:`ip_ratio` of the design when the caller has it already.
    """
    g = frequency_constraints(modal, config)
    ratio = ip_ratio(config, design) if ratio is None else ratio
    g["autorotation"] = 1.0 - ratio / config.constraints.ip_ratio_min
    return g


def cheap_constraints_batch(config: Config, designs) -> np.ndarray:
    """The cheap constraints of many parametric designs, without the reference path.

    Parameters
    ----------
    config : Config
        Simulator configuration (parametric blade).
    designs : array (n, 15) or list of dict
        Complete structural designs (columns in the order of
        :data:`simulator.design.STRUCTURAL_NAMES`).

    Returns
    -------
    array (n, 8)
        g <= 0 feasible, columns :data:`CHEAP_CONSTRAINT_NAMES`; equal to
        :func:`cheap_constraints` to rounding.
    """
    freq = modal_frequencies(config, design_matrix(designs))
    fundamental = {k: freq.frequency(k, 1) for k in ("lag", "flap", "torsion")}
    g = _frequency_g(fundamental, freq.per_rev, config)
    ip = rotor_polar_inertia_batch(config, freq.mass)
    ip0 = modal_mesh(config).baseline_polar_inertia
    g["autorotation"] = 1.0 - (ip / ip0) / config.constraints.ip_ratio_min
    return np.column_stack([g[name] for name in CHEAP_CONSTRAINT_NAMES])
