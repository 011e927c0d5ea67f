"""CI proves the README: ``.ci/run`` runs the README's test command, character for character."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text("utf-8")
    block = re.search(r"this is what CI runs, `\.ci/run`\):\n\n```bash\n(.+?)\n```", readme,
                      re.S)
    assert block is not None, "the README's test command block is missing"
    command = block.group(1).strip()
    assert "pytest" in command and "foldfin compile" in command
    ci = [line for line in (ROOT / ".ci" / "run").read_text("utf-8").splitlines()
          if line.strip() and not line.startswith("#")]
    assert ci[-1] == command
