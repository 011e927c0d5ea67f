"""The model's tables of slots (foldfin.model.layout) and of P (foldfin.model.packing): unique
names, index constants that match their names, units everywhere, and Results that carry exactly
the recorded slots with the table's units."""

import numpy as np
import pytest

from foldfin.config.presets import get_config
from foldfin.model import layout, packing, scenario
from foldfin.result import CHANNELS
from foldfin.simulation import simulate

TABLES = {"I_": layout.STATE_TABLE, "O_": layout.OUTPUT_TABLE, "D_": layout.DISCRETE_TABLE}


def constants(module, prefix):
    return {name: value for name, value in vars(module).items()
            if name.startswith(prefix) and name[len(prefix):].isupper()
            and isinstance(value, int)}


@pytest.mark.parametrize("prefix", sorted(TABLES))
def test_table_names_are_unique_and_have_units(prefix):
    table = TABLES[prefix]
    names = [slot.name for slot in table]
    assert len(set(names)) == len(names)
    for slot in table:
        assert isinstance(slot, layout.Slot)
        assert slot.name.isidentifier()
        assert slot.unit.strip() and slot.meaning.strip(), slot
        assert slot.kind in layout.KINDS, slot


@pytest.mark.parametrize("prefix", sorted(TABLES))
def test_every_slot_has_its_index_constant(prefix):
    table = TABLES[prefix]
    for i, slot in enumerate(table):
        assert getattr(layout, prefix + slot.name.upper()) == i, slot.name


def test_every_index_constant_names_its_slot():
    blocks = {"I_Q_FIN", "I_NU", "I_MOD"}  # block starts, checked below
    for prefix, table in TABLES.items():
        names = [slot.name.upper() for slot in table]
        for name, value in constants(layout, prefix).items():
            if name in blocks:
                continue
            assert names[value] == name[len(prefix):], name
    assert layout.I_Q_FIN == layout.I_THETA_L
    assert layout.I_NU == layout.I_V_X
    assert layout.I_MOD == layout.I_MOD_INT_L
    assert layout.STATE_NAMES[layout.I_Q_FIN:layout.I_Q_FIN + layout.N_Q_FIN] \
        == layout.FIN_COORDS
    assert layout.FIN_COORDS[layout.FIN_STRIDE] == "theta_R"
    for i in range(layout.N_Q_FIN):
        slot = layout.I_Q_FIN + i
        assert layout.STATE_NAMES[slot + layout.DOT_OFFSET] == layout.STATE_NAMES[slot] + "_dot"


def test_nu_indices_are_the_velocity_block():
    assert layout.N_NU == 9 and layout.N_BODY == 3
    for name, value in constants(layout, "J_").items():
        assert layout.STATE_NAMES[layout.I_NU + value].upper() == name[2:], name


def test_generated_parameter_slots():
    assert len(set(layout.GEN_PARAM_NAMES)) == layout.N_GEN
    for name in layout.GEOMETRY_NAMES:
        assert getattr(layout, "G_" + name.upper()) == layout.GEN_PARAM_NAMES.index(name)


def test_p_slots_are_named_by_the_one_names_tuple():
    assert len(set(packing.SCALAR_NAMES)) == len(packing.SCALAR_NAMES)
    for name, unit, meaning in packing.SCALARS:
        assert unit and meaning, name
        assert getattr(packing, "P_" + name.upper()) == packing.P_INDEX[name], name
    slots = constants(packing, "P_")
    ranges = {"P_NODES", "P_WEIGHTS"}
    assert set(slots) - ranges == {"P_" + n.upper() for n in packing.SCALAR_NAMES}
    assert sorted(packing.P_INDEX.values()) == list(range(layout.N_GEN, packing.P_NODES))
    assert packing.N_P == packing.P_WEIGHTS + packing.MAX_GAUSS


def test_pack_stores_the_option_codes():
    config = get_config("literal").with_overrides({
        "drive.mode": "turn-right", "options.passive_fin": "locked",
        "options.coupling": "full", "options.hinge_stops": "spring-damper",
        "options.soft_side": "power-trailing", "options.modulation_sign": "printed"})
    P = packing.pack(config)
    assert int(P[packing.P_MODE]) == packing.MODE_TURN_RIGHT
    assert int(P[packing.P_PASSIVE_FIN]) == packing.PASSIVE_LOCKED
    assert int(P[packing.P_COUPLING]) == packing.COUPLING_FULL
    assert int(P[packing.P_HINGE_STOPS]) == packing.STOPS_SPRING_DAMPER
    assert P[packing.P_SOFT_SIGN] == -1.0 and P[packing.P_MODULATION_SIGN] == 1.0
    y = scenario.initial_state(config)
    rest = config.joint.rest_angle
    np.testing.assert_array_equal(
        y[layout.I_GAMMA_L1:layout.I_GAMMA_L1 + 2], -packing.SOFT_SIGNS[0] * rest)
    np.testing.assert_array_equal(
        y[layout.I_GAMMA_R1:layout.I_GAMMA_R1 + 2], -packing.SOFT_SIGNS[1] * rest)


def test_result_channels_cover_the_table():
    recorded = list(layout.RECORDED)
    assert {slot.name for slot in recorded} == {
        slot.name for slot in layout.STATE_TABLE + layout.OUTPUT_TABLE
        if slot.kind != layout.INTERNAL}
    standard = [slot for slot in recorded if slot.kind == layout.STANDARD]
    assert list(CHANNELS) == [slot.name for slot in standard]
    assert all(CHANNELS[slot.name] == (slot.unit, slot.meaning) for slot in standard)
    config = get_config("paper").with_overrides({"run.duration": 6.0})
    result = simulate(config)
    assert result.names == [slot.name for slot in recorded]
    assert result.units == {slot.name: slot.unit for slot in recorded}


def test_the_channels_doc_is_written_from_the_table():
    # docs/channels.md reads the one channel table: regenerate it with
    # `python scripts/channels_doc.py` when the table changes.
    import runpy
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    script = runpy.run_path(str(root / "scripts" / "channels_doc.py"))
    assert (root / "docs" / "channels.md").read_text(encoding="utf-8") == \
        script["channels_markdown"]()


def test_the_channels_doc_lists_a_six_dof_run_s_channels(spatial_kernels_compiled):
    # the doc's six-DOF table is the channels, order and units of a real six-DOF run
    import runpy
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    table = runpy.run_path(str(root / "scripts" / "channels_doc.py"))["spatial_channels"]()
    config = get_config("paper").with_overrides({"body3d.dynamics": "six-dof",
                                                 "drive.frequency": 2.0, "run.duration": 2.0})
    result = simulate(config)
    assert result.names == [slot.name for slot in table]
    assert result.units == {slot.name: slot.unit for slot in table}
