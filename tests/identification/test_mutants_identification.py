"""Behaviour the mutation campaign found untested in ``identification/``."""

from __future__ import annotations

import numpy as np
import pytest
from test_record_load import encoder_sidecar

from foldfin.formats import toml
from foldfin.identification.record_load import RecordError, load_record


def test_a_record_without_any_channel_of_a_group_names_every_alternative(tmp_path):
    # an encoder record needs theta_R or theta_L: one with neither (only a column it
    # ignores) says both names
    t = np.arange(50) / 100.0
    (tmp_path / "bad.csv").write_text("t,junk\n" + "".join(f"{x},1\n" for x in t))
    side = {**encoder_sidecar(), "columns": {"t": "s"}, "ignore": ["junk"]}
    del side["sensor_settings"]
    (tmp_path / "bad.toml").write_text(toml.dumps({"kind": "encoder", "data": "bad.csv",
                                                   **side}))
    with pytest.raises(RecordError) as exc:
        load_record(tmp_path / "bad.toml")
    assert "columns: a encoder record needs one of theta_R, theta_L" in str(exc.value)
