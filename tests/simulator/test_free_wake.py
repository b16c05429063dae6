"""The free-vortex wake against closed-form and published references.

Kernels: the straight filament (Biot-Savart, Gamma / (2 pi h) for a long
line), the ring centre (Gamma / (2 a)), the Vatistas n = 2 profile and its
potential limit, Squire's core growth. A hover wake of uniform disk
loading (constant circulation): it converges, and its induced power is at
or above momentum theory, kappa = C_Pi / (C_T^1.5 / sqrt 2) in 1.05-1.3
(Leishman, *Principles of Helicopter Aerodynamics*, 2nd ed. 2006, sec.
2.6), and its disk inflow is momentum theory's. Forward flight at mu = 0.35
with uniform loading: the skewed wake at
the disk centre against the vortex cylinder (Coleman, Feingold & Stempin,
NACA ARR L5E10, 1945; Castles & De Leeuw, NACA Report 1184, 1954: C_T /
(2 V), Glauert's value, and the slope tan(chi/2) along the longitudinal
diameter), rigid and relaxed; the wake's time-averaged inflow over the disk
within 10 % of Glauert's, and the blade's own trailed vorticity as what
raises the inflow at its own stations (a share falling as 1/N_b). The
comparison with Landgrebe's tip-vortex geometry, which the wake does not
meet within the tolerance asked, is measured in docs/inflow.md. The
trimmed baseline with the free wake is the slow test.
"""

import math

import numpy as np
import pytest

from simulator.config import config_from_dict
from simulator.errors import InputError
from simulator.inflow import momentum_inflow
from simulator.inflow.free_wake.biot_savart import core_radius, induced_velocity, wake_velocity
from simulator.inflow.free_wake.geometry import Loading, WakeGrid, vortex_system
from simulator.inflow.free_wake.rotor_wake import rotor_loading
from simulator.inflow.free_wake.validation import (
    disk_inflow,
    first_harmonic,
    gauss_stations,
    uniform_wake,
)

CHORD = 0.05498  # c / R of the paper's rotor
N_B = 4


def _velocity(points, a, b, gamma, rc):
    out = np.zeros((len(points), 3))
    induced_velocity(np.asarray(points, float), np.asarray(a, float), np.asarray(b, float),
                     np.asarray(gamma, float), np.asarray(rc, float), out)
    return out


def test_straight_filament_matches_biot_savart_and_the_infinite_line():
    gamma, h = 2.0, 0.3
    # finite segment along +x, the point at -y: -z, Gamma / (4 pi h) (cos theta_1 - cos theta_2)
    a, b = [[-1.0, 0.0, 0.0]], [[2.0, 0.0, 0.0]]
    v = _velocity([[0.0, -h, 0.0]], a, b, [gamma], [1e-9])[0]
    exact = gamma / (4.0 * math.pi * h) * (2.0 / math.hypot(2.0, h) + 1.0 / math.hypot(1.0, h))
    assert v[0] == pytest.approx(0.0, abs=1e-15)
    assert v[1] == pytest.approx(0.0, abs=1e-15)
    assert -v[2] == pytest.approx(exact, rel=1e-3)
    # a long line: Gamma / (2 pi h) within 0.1 %
    v = _velocity([[0.0, h, 0.0]], [[-1e4, 0.0, 0.0]], [[1e4, 0.0, 0.0]], [gamma], [1e-9])[0]
    assert v[2] == pytest.approx(gamma / (2.0 * math.pi * h), rel=1e-3)


def test_ring_centre_is_gamma_over_twice_the_radius():
    gamma, radius, n = 1.5, 0.8, 720
    t = np.linspace(0.0, 2.0 * math.pi, n + 1)
    ring = np.stack([radius * np.cos(t), radius * np.sin(t), np.zeros_like(t)], axis=1)
    v = _velocity([[0.0, 0.0, 0.0]], ring[:-1], ring[1:], np.full(n, gamma),
                  np.full(n, 1e-6))[0]
    # counter-clockwise from above: the velocity at the centre is up
    assert v[2] == pytest.approx(gamma / (2.0 * radius), rel=1e-3)
    assert abs(v[0]) + abs(v[1]) < 1e-10


def test_vatistas_core_profile_and_its_potential_limit():
    gamma, rc = 1.0, 0.05
    h = np.array([0.0, 0.5 * rc, rc, 2.0 * rc, 20.0 * rc, 200.0 * rc])
    pts = np.stack([np.zeros_like(h), h, np.zeros_like(h)], axis=1)
    v = _velocity(pts, [[-1e5, 0.0, 0.0]], [[1e5, 0.0, 0.0]], [gamma], [rc])[:, 2]
    vatistas = gamma * h / (2.0 * math.pi * np.sqrt(rc**4 + h**4))
    assert np.allclose(v, vatistas, rtol=1e-6, atol=1e-12)
    assert v[0] == 0.0
    # the peak swirl of n = 2 is at h = r_c: Gamma / (2 pi r_c) / sqrt 2
    assert v[2] == pytest.approx(gamma / (2.0 * math.pi * rc) / math.sqrt(2.0), rel=1e-6)
    # far from the core, the potential vortex within 0.1 %
    assert v[-1] == pytest.approx(gamma / (2.0 * math.pi * h[-1]), rel=1e-3)


def test_the_wake_kernel_is_the_sum_over_every_blades_segments():
    # wake_velocity (single precision, grouped by time) against the double-precision sum of
    # the segments of blade 1's system at time (j + offset_k) for every blade k
    rng = np.random.default_rng(3)
    n_t, n_s, offsets = 6, 7, np.array([0, 3], dtype=np.int64)
    a, b = rng.normal(size=(n_t, n_s, 3)), rng.normal(size=(n_t, n_s, 3))
    gamma, rc = rng.normal(size=(n_t, n_s)), rng.uniform(0.01, 0.1, size=(n_t, n_s))
    points, times = rng.normal(size=(20, 3)), rng.integers(0, n_t, size=20)
    got = np.zeros((20, 3))
    wake_velocity(points, times, a, b, gamma, rc, offsets, got)
    for p in range(20):
        want = np.zeros((1, 3))
        for k in offsets:
            t = (times[p] + k) % n_t
            induced_velocity(points[p:p + 1], a[t], b[t], gamma[t], rc[t], want)
        assert np.allclose(got[p], want[0], rtol=1e-5, atol=1e-5 * np.abs(want).max())


def test_core_growth_follows_squire_with_the_turbulent_viscosity():
    nu, omega, r0 = 1.46e-5, 44.5, 0.027
    rc = core_radius(r0, [0.0, 2.0 * math.pi], 20.0, nu, omega, 1e-4)
    assert rc[0] == pytest.approx(r0)
    delta = 1.0 + 1e-4 * 20.0 / nu
    assert rc[1] == pytest.approx(math.sqrt(r0**2 + 4 * 1.25643 * delta * nu * 2 * math.pi / omega))


def _grid(n_psi, turns, far_turns, near_deg=30.0):
    r, edges = gauss_stations()
    n_near = round(near_deg / (360.0 / n_psi))
    return WakeGrid(N_B, n_psi, n_near, round(turns * n_psi), round(far_turns * n_psi), r, edges,
                    0.1 * CHORD, 0.5 * CHORD, 1.46e-5 / (44.5 * 4.91**2), 1e-4)


def test_hover_wake_converges_and_its_induced_power_is_above_momentum_theory():
    grid = _grid(36, 3, 4)
    wake = uniform_wake(grid, 0.005, 0.0, 0.0, 40)
    assert wake["change"] < 1e-3
    assert wake["CT"] == pytest.approx(0.005, rel=1e-12)
    assert 1.05 <= wake["kappa"] <= 1.3
    # the wake's own inflow over the disk is momentum theory's sqrt(C_T / 2) (measured 1.002);
    # 5 %: the wake ends 7 turns down (1.7 R), the root cut-out carries no load
    shape = (grid.n_psi, grid.r.size)
    load = Loading(np.full(shape, wake["gamma"]), np.zeros(shape), 0.0, 0.0)
    disk = disk_inflow(grid, load, np.full(shape, math.sqrt(0.0025)), wake["tip"])
    assert disk["mean"] == pytest.approx(math.sqrt(0.0025), rel=0.05)


MU, ALPHA_S, CT_FF = 0.35, math.radians(6.0), 0.005


def _forward_case(cut, n_blades=N_B, turns=2.0, sweeps=0):
    """Uniform loading at mu = 0.35, shaft 6 deg forward: grid, loading, wake, Glauert, chi."""
    mu_x, lam_free = MU * math.cos(ALPHA_S), MU * math.sin(ALPHA_S)
    r, edges = gauss_stations(12, cut)
    grid = WakeGrid(n_blades, 36, 3, round(turns * 36), 0, r, edges, 0.1 * CHORD, 0.5 * CHORD,
                    1.46e-5 / (44.5 * 4.91**2), 1e-4)
    wake = uniform_wake(grid, CT_FF, mu_x, lam_free, sweeps)
    lam_i, lam = momentum_inflow(CT_FF, mu_x, lam_free)
    shape = (grid.n_psi, r.size)
    load = Loading(np.full(shape, wake["gamma"]), np.zeros(shape), mu_x, lam_free)
    return grid, load, np.full(shape, lam_i), wake, lam_i, math.atan2(mu_x, lam)


def _on_the_diameter(grid, load, table, tip, x):
    """Time-averaged lambda_i at the points (x, 0, 0) of the longitudinal diameter."""
    a, b, g, rc = vortex_system(grid, load, table, tip)
    pts = np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1)
    lam, out = np.zeros(x.size), np.zeros((x.size, 3))
    passage = grid.n_psi // grid.n_blades
    for t in range(passage):
        wake_velocity(pts, np.full(x.size, t, dtype=np.int64), a, b, g, rc, grid.offsets, out)
        lam -= out[:, 2]
    return lam / passage


def test_skewed_wake_at_the_disk_centre_is_the_vortex_cylinder():
    # Coleman, Feingold & Stempin (1945); Castles & De Leeuw (1954): the rigid skewed cylinder of
    # a uniformly loaded disk induces C_T / (2 V) at the centre (Glauert's value), with the
    # slope tan(chi/2) along the longitudinal diameter. Rigid wake, no root cut-out, 2 turns
    # (the wake ends 4.4 R downstream) and 10 deg steps: 2 % on the centre value, 3 % on the
    # slope (a 36-blade rigid wake of 8 turns at 5 deg gives 1.001 and 0.898 / 0.882).
    # The relaxed wake is not the rigid cylinder (its distortion): within 10 % of it.
    x = np.linspace(-0.3, 0.3, 13)
    for sweeps, centre_tol, slope_tol in ((0, 0.02, 0.03), (12, 0.02, 0.10)):
        grid, load, table, wake, lam_i, chi = _forward_case(0.0, sweeps=sweeps)
        lam = _on_the_diameter(grid, load, table, wake["tip"], x)
        assert lam[6] == pytest.approx(lam_i, rel=centre_tol)
        slope = np.polyfit(x, lam, 1)[0] / lam[6]
        assert slope == pytest.approx(math.tan(0.5 * chi), rel=slope_tol)


def test_forward_flight_disk_inflow_is_glauert_and_the_blades_own_wake_adds_to_it():
    # relaxed wake, root cut-out 0.2: the time-averaged inflow over the disk (the actuator
    # disk's quantity) within 10 % of Glauert; a blade's own stations see more (the
    # lifting line's own trailers), a share that falls as 1/N_b at the same thrust.
    grid, load, table, wake, lam_i, _ = _forward_case(0.2, sweeps=12)
    disk = disk_inflow(grid, load, table, wake["tip"])
    assert disk["mean"] == pytest.approx(lam_i, rel=0.10)
    blades_4 = first_harmonic(grid, wake["inflow"])["mean"]
    grid12, load12, table12, wake12, _, _ = _forward_case(0.2, n_blades=12)
    blades_12 = first_harmonic(grid12, wake12["inflow"])["mean"]
    disk12 = disk_inflow(grid12, load12, table12, wake12["tip"])["mean"]
    assert blades_4 > 1.15 * disk["mean"]
    assert (blades_4 - disk["mean"]) > 3.0 * (blades_12 - disk12) > 0.0


def test_the_circulation_turns_sign_in_the_reverse_flow_region():
    # Kutta-Joukowski: the same lift with the air reaching the trailing edge first needs the
    # opposite bound circulation; Gamma = L' / (rho |V|) is turned where r + mu_x sin psi < 0
    r = np.array([0.1, 0.3, 0.5])
    gamma = np.ones((72, 3))
    load = rotor_loading(gamma, np.zeros((72, 3)), r, 36, 0.0, 1.0, 1.0, 0.35, 0.0)
    psi = np.arange(36) * 2.0 * math.pi / 36
    reverse = r[None, :] + 0.35 * np.sin(psi)[:, None] < 0.0
    assert reverse.sum() > 0 and np.all(load.gamma[reverse] == -1.0)
    assert np.all(load.gamma[~reverse] == 1.0)


def test_free_wake_configuration_is_validated():
    cfg = config_from_dict({"models": {"inflow": "free-wake"}})
    assert cfg.free_wake.turns == 2.0
    for bad, field in (({"free_wake": {"azimuth_step_deg": 7.0}}, "free_wake.azimuth_step_deg"),
                       ({"free_wake": {"relaxation": 0.0}}, "free_wake.relaxation"),
                       ({"free_wake": {"turns": 0.5, "far_wake_turns": 1.0}},
                        "free_wake.far_wake_turns"),
                       ({"free_wake": {"bogus": 1}}, "free_wake.bogus")):
        with pytest.raises(InputError) as err:
            config_from_dict({"models": {"inflow": "free-wake"}, **bad})
        assert err.value.field == field


@pytest.mark.slow
def test_baseline_trims_with_the_free_wake_and_reports_it():
    from simulator.evaluate import evaluate_detailed

    config = {"models": {"inflow": "free-wake"}}
    result, details = evaluate_detailed(None, config)
    assert result.converged, result.reason
    wake = result.to_dict()["inflow"]["wake"]
    cfg = config_from_dict(config)
    assert wake["converged"] and 1 <= wake["updates"] <= cfg.free_wake.max_updates
    assert wake["geometry_change_R"] < cfg.free_wake.tolerance
    assert max(abs(v) for v in result.trim["residuals"].values()) < cfg.numerics.trim_tol
    # the wake's inflow differs from the starting (Drees) table and is what the rotor used
    lam = details.trim.revolution.field("lam_i")[:, 0, :]
    assert np.allclose(lam, details.setup.inflow.table, atol=1e-12)
    stall = result.stall
    assert stall["outboard"]["r_over_R"] >= 0.7 and 180.0 <= stall["psi_deg"] < 360.0
    # a nearby design starts from the baseline's wake and converges too
    other, _ = evaluate_detailed({"theta1_deg": 0.0, "t1_2": 2.0}, config)
    assert other.converged, other.reason
    assert not other.inflow["wake"]["cold_restart"]
