"""Every number of the golden runs, bitwise (issue 7: a refactor must not move any number).

The goldens were recorded by ``scripts/record_goldens.py`` (the reason is stored in the file).
There is no tolerance: a digest is of the exact float64 bytes of a whole channel, and metrics
are compared as ``float.hex``; any change of the last bit of any sample fails and names the
channel or metric. The golden of the quick reproduction's runs table is checked in
``tests/studies/test_reproduce.py``, on the runs its ``quick_run`` made, so the quick study
runs once in the suite.
"""

import json

import pytest
from golden_cases import CASES, GOLDEN_FILE, run_case

GOLDENS = json.loads(GOLDEN_FILE.read_text())


@pytest.mark.parametrize("name", sorted(CASES))
def test_golden_run_is_bitwise_unchanged(name):
    want = GOLDENS["runs"][name]
    got = run_case(name)
    assert got["status"] == want["status"]
    assert got["n_samples"] == want["n_samples"]
    assert sorted(got["channels"]) == sorted(want["channels"])
    changed = [ch for ch in want["channels"] if got["channels"][ch] != want["channels"][ch]]
    assert not changed, f"channels changed: {changed}"
    changed = {k: (got["metrics"].get(k), v) for k, v in want["metrics"].items()
               if got["metrics"].get(k) != v}
    assert not changed, f"metrics changed (got, golden): {changed}"


def test_the_paper_speed_is_the_one_the_issue_quotes():
    # The golden file itself is checked against the figure quoted in issue 7, so that a
    # regenerated golden cannot silently carry a different number.
    speed = float.fromhex(GOLDENS["runs"]["paper_T2_straight_0.75Hz"]["metrics"]
                          ["mean_speed_m_s"])
    assert speed == 0.18706843394649375
