"""The fast modal path against the reference path, and its batch constraints.

The fast path (:mod:`simulator.structure.fast_modal`) is the same model as
:func:`simulator.structure.modes.blade_modes` arranged for many designs: its
frequencies must equal the reference ones to rounding (1e-9 relative; the
eigenproblems are solved by different LAPACK drivers) and identify the same
modes; its compiled thin-walled sections must equal the reference section.
"""

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from simulator.config import Config, config_from_dict
from simulator.constraints import (
    CHEAP_CONSTRAINT_NAMES,
    cheap_constraints,
    cheap_constraints_batch,
)
from simulator.design import STRUCTURAL_VARIABLES, baseline_design, validate_design
from simulator.errors import InputError
from simulator.structure.blade import section_template
from simulator.structure.fast_modal import modal_frequencies
from simulator.structure.modes import blade_modes
from simulator.structure.section import section_properties, section_properties_batch

DESIGNS = st.fixed_dictionaries({
    v.name: st.floats(v.lower, v.upper, allow_nan=False) for v in STRUCTURAL_VARIABLES
})


def _assert_same_as_reference(config, design, fast, row):
    modal = blade_modes(config, design)
    assert list(fast.kind[row]) == list(modal.kind)
    assert list(fast.index[row]) == list(modal.index)
    np.testing.assert_allclose(fast.per_rev[row], modal.per_rev, rtol=1e-9, atol=0)
    return modal


@settings(max_examples=20, deadline=None)
@given(DESIGNS)
def test_in_bound_designs_have_finite_positive_ordered_frequencies_equal_to_reference(design):
    config = Config()
    design = validate_design(design)
    fast = modal_frequencies(config, [design])
    f = fast.per_rev[0]
    assert np.all(np.isfinite(f)) and np.all(f > 0)
    assert np.all(np.diff(f) >= 0)
    assert sorted(fast.kind[0]) == sorted(["flap"] * 3 + ["lag"] * 2 + ["torsion"] * 2
                                          + ["axial"])
    modal = _assert_same_as_reference(config, design, fast, 0)
    g = cheap_constraints_batch(config, [design])[0]
    ref = cheap_constraints(modal, config, design)
    # the resonance margin divides a frequency error by 0.05 /rev
    np.testing.assert_allclose(g, [ref[n] for n in CHEAP_CONSTRAINT_NAMES], rtol=0, atol=1e-7)


@settings(max_examples=20, deadline=None)
@given(st.floats(1.0, 8.0), st.floats(1.0, 12.0), st.floats(1.0, 12.0), st.floats(0.0, 1.4))
def test_compiled_box_sections_equal_the_reference_section(t1, t2, t3, ns):
    template = section_template(Config())
    batch = section_properties_batch(template, [t1 * 1e-3], [t2 * 1e-3], [t3 * 1e-3], [ns])
    ref = section_properties(replace(template, t1=t1 * 1e-3, t2=t2 * 1e-3, t3=t3 * 1e-3,
                                     nonstructural_mass=ns))
    for name, value in batch.items():
        assert value[0] == pytest.approx(getattr(ref, name), rel=1e-12, abs=1e-15), name


def test_batch_of_designs_with_the_baseline_equals_reference_row_by_row():
    config = Config()
    rng = np.random.default_rng(7)
    tipped = {**baseline_design(), "mns": 0.2, "theta1_deg": -2.0}  # the baseline blade
    designs = [baseline_design(), tipped] + [
        {v.name: rng.uniform(v.lower, v.upper) for v in STRUCTURAL_VARIABLES} for _ in range(3)
    ]
    fast = modal_frequencies(config, designs)
    for row, design in enumerate(designs):
        _assert_same_as_reference(config, design, fast, row)
    assert fast.frequency("flap", 1)[0] == pytest.approx(1.125, rel=0.01)
    X = np.array([[d[v.name] for v in STRUCTURAL_VARIABLES] for d in designs])
    np.testing.assert_array_equal(cheap_constraints_batch(config, X),
                                  cheap_constraints_batch(config, designs))


def test_other_mesh_and_mode_count_follow_the_reference():
    config = config_from_dict({"numerics": {"elements": 9}, "models": {"modes": 6}})
    design = validate_design({"t2_3": 9.0, "mns": 0.2, "theta1_deg": -3.0})
    _assert_same_as_reference(config, design, modal_frequencies(config, [design]), 0)


def test_tabulated_blade_and_bad_walls_are_input_errors():
    tabulated = config_from_dict({"blade": {"kind": "tabulated"}})
    with pytest.raises(InputError, match="blade.kind"):
        modal_frequencies(tabulated, [baseline_design()])
    with pytest.raises(InputError, match="designs"):
        modal_frequencies(Config(), np.zeros((2, 3)))
    deep = config_from_dict({"blade": {"spar_height": 0.012}})
    with pytest.raises(InputError, match="t1"):
        modal_frequencies(deep, [validate_design({"t1_2": 7.0})])
