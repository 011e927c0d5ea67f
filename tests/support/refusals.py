"""Test helper: what every refused command must look like (``foldfin.cli.common``'s rules)."""

from pathlib import Path


def assert_refused(result, *needles: str, code: int = 2, quiet_stdout: bool = False,
                   where: Path | None = None) -> str:
    """Assert a CliRunner ``result`` is a refusal: exit ``code``, one stderr line ``error:
    ...`` holding every needle, no traceback; with ``quiet_stdout`` nothing on stdout, with
    ``where`` nothing written into that folder. Returns the line."""
    assert result.exit_code == code, (result.exit_code, result.stdout, result.stderr)
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    assert "Traceback" not in result.output
    if quiet_stdout:
        assert result.stdout == ""
    if where is not None:
        assert list(where.iterdir()) == [], "something was written"
    return lines[0]
