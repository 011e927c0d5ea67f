"""Property test of every input file's schema (issue 8): random wrong types, out-of-range values,
unknown keys and missing required keys, in every section of a configuration file, a FIT.toml,
a sweep file, a record sidecar and a video's sidecar (``foldfin track``, ``track-panel``).

Each example starts from a valid document, plants one mistake at a field drawn from the
file's own schema (``formats.schema``; a configuration field's kind from
``config.params.field_kind``), and asserts what a user must see: one line, starting with the
file's name, naming the field's path, and no other exception than ``ValueError``. Through the
real command line (``CliRunner``) the same mistakes give exit 2, one ``error:`` line, no
traceback, and leave an existing output folder byte-identical.

The examples are derandomised (``derandomize=True``): CI runs the same ones on every machine,
so a failure reproduces; ``max_examples`` keeps the module to some seconds.
"""

from __future__ import annotations

import copy
import math
import shutil
import tempfile
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import foldfin.data
from foldfin import cli
from foldfin.config.files import load_toml
from foldfin.config.params import FIELD_TYPES, Config, field_kind
from foldfin.formats import toml
from foldfin.formats.schema import (
    Anything,
    Boolean,
    Integer,
    ListOf,
    Number,
    OneOf,
    Table,
    TableList,
    Text,
)
from foldfin.identification.record_format import SIDECAR
from foldfin.identification.record_load import load_record
from foldfin.identification.spec import FIT_FILE, TRUTH_FILE, load_fit_spec
from foldfin.sweep.spec import SWEEP_FILE, Sweep

EXAMPLE = Path(foldfin.data.__file__).parent / "example_tank"
PROPERTY = settings(max_examples=60, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow])
CLI_PROPERTY = settings(max_examples=12, deadline=None, derandomize=True, database=None,
                        suppress_health_check=[HealthCheck.too_slow])

# ----------------------------------------------------------------------- wrong values

_SCALARS = st.one_of(st.text(max_size=8), st.booleans(), st.integers(-5, 5),
                     st.floats(allow_nan=False, allow_infinity=False, width=32))
_LISTS = st.lists(_SCALARS, min_size=1, max_size=3)
_TABLES = st.dictionaries(st.sampled_from(["a", "b"]), st.integers(0, 3), min_size=1)


def _is(kind: Any, value: Any) -> bool:
    """Whether ``value`` would pass ``kind`` (so that a drawn value is surely wrong)."""
    try:
        kind.check(value, "f", "p")
    except ValueError:
        return False
    return True


def wrong_values(kind: Any) -> st.SearchStrategy:
    """Values ``kind`` must refuse: other types, and values out of its range or choices."""
    extra: list[st.SearchStrategy] = []
    if isinstance(kind, Number):
        extra.append(st.just(math.nan))
        if kind.low > -math.inf:
            extra.append(st.just(kind.low - 1.0))
        if kind.high < math.inf:
            extra.append(st.just(kind.high + 1.0))
        extra.append(st.sampled_from(["1.0", "0", "one"]))  # quoted numbers are not numbers
        extra.append(st.sampled_from([10**400, -10**400]))  # no float holds them
    elif isinstance(kind, Integer):
        extra += [st.just(kind.minimum - 1), st.just(2**63), st.just(1.5), st.just("3"),
                  st.sampled_from([10**400, -10**400])]
    elif isinstance(kind, Boolean):
        extra += [st.sampled_from(["false", "true", "no"]), st.sampled_from([0, 1])]
    elif isinstance(kind, Text) and kind.choices:
        extra.append(st.text(min_size=1, max_size=8).filter(lambda s: s not in kind.choices))
    elif isinstance(kind, ListOf):
        extra.append(wrong_values(kind.item).map(lambda v: [v]))
    return st.one_of(_SCALARS, _LISTS, _TABLES, *extra).filter(lambda v: not _is(kind, v))


# ----------------------------------------------------------------------- where to plant


def tables(schema: Table, doc: dict, path: tuple = ()):
    """(schema, table, path) of ``doc`` and of every table inside it that a schema types."""
    yield schema, doc, path
    for key, value in doc.items():
        kind = schema.fields.get(key, schema.extra)
        if isinstance(kind, OneOf):
            kind = next((k for k in kind.kinds if isinstance(k, Table)), None)
        if isinstance(kind, Table) and isinstance(value, dict):
            yield from tables(kind, value, path + (key,))
        if isinstance(kind, TableList) and isinstance(value, list):
            for k, item in enumerate(value):
                yield from tables(kind.table, item, path + (key, k))


def leaves(schema: Table, doc: dict) -> list[tuple[tuple, Any]]:
    """(path, kind) of every field the schema types at ``doc`` (present or not), in every
    table and array of tables that ``doc`` holds."""
    out = []
    for kind, table, path in tables(schema, doc):
        out += [(path + (key,), k) for key, k in kind.fields.items()
                if not isinstance(k, Anything)]
        if kind.extra is not None and not isinstance(kind.extra, Anything):
            out += [(path + (key,), kind.extra) for key in table if key not in kind.fields]
    return out


def closed_tables(schema: Table, doc: dict) -> list[tuple]:
    """Paths of the tables in ``doc`` that refuse unknown keys (``()`` is the top)."""
    return [path for kind, _, path in tables(schema, doc)
            if kind.extra is None and not kind.by_suffix]


def required(schema: Table, doc: dict) -> list[tuple]:
    """Paths of the required keys that ``doc`` holds."""
    return [path + (key,) for kind, table, path in tables(schema, doc)
            for key in kind.required if key in table]


def dotted(path: tuple) -> str:
    """The path as a message writes it: ``stage[1].parameters.x`` (arrays count from 1)."""
    text = ""
    for part in path:
        text += f"[{part + 1}]" if isinstance(part, int) else (f".{part}" if text else part)
    return text


def planted(doc: dict, path: tuple, value: Any = None, *, remove: bool = False) -> dict:
    """A deep copy of ``doc`` with ``value`` at ``path`` (or the key removed); missing
    tables on the way are created."""
    doc = copy.deepcopy(doc)
    node = doc
    for part in path[:-1]:
        node = node[part] if isinstance(part, int) else node.setdefault(part, {})
    if remove:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return doc


@st.composite
def mistakes(draw, schema: Table, doc: dict) -> tuple[dict, str]:
    """(a document with one mistake, the dotted path the message must name)."""
    what = draw(st.sampled_from(["type", "type", "unknown", "missing"]))
    needs = required(schema, doc)
    if what == "missing" and needs:
        path = draw(st.sampled_from(needs))
        return planted(doc, path, remove=True), dotted(path)
    if what == "unknown":
        path = draw(st.sampled_from(closed_tables(schema, doc)))
        key = "zz_" + draw(st.text("abcdefgh", min_size=1, max_size=6))
        node = doc
        for part in path:
            node = node[part]
        return planted(doc, path + (key,), 1.0), dotted(path + (key,))
    path, kind = draw(st.sampled_from(leaves(schema, doc)))
    return planted(doc, path, draw(wrong_values(kind))), dotted(path)


# ----------------------------------------------------------------------- valid documents

FIT = toml.read_toml(EXAMPLE / "fit.toml")
FIT["fit"] = {"workers": 1, "seed": 0, "confidence": 0.95, "max_nfev": 4}
FIT["stage"][0]["frequencies"] = [0.75, 1.0]
FIT["stage"][0]["objective"] = {"hinge_channels": ["theta_L"], "offset_bounds_s": [-1, 1]}
FIT["config"] = str(EXAMPLE / "robot.toml")
FIT["truth"] = str(EXAMPLE / "truth.toml")
SIDE = toml.read_toml(EXAMPLE / "bench" / "A_free_decay.toml")
SIDE.update({"max_gap_samples": 0, "rows": 480, "ignore": [], "allow_implausible": False,
             "notes": "free"})
SIDE["time"].update({"clock": "bench", "align": "none"})
SIDE["columns"]["angle"] = {"channel": "angle", "unit": "deg"}
SIDE["sensor_settings"] = {"zero_deg": {"angle": 0.0}, "bias_deg": {"angle": 0.0},
                           "led_threshold": 0.5, "rounding": "round", "y_axis": "up"}


def config_doc() -> dict:
    doc: dict[str, Any] = {"preset": "paper", "fin": "T2"}
    for key in FIELD_TYPES:
        section, name = key.split(".")
        doc.setdefault(section, {})[name] = getattr(getattr(Config(), section), name)
    return doc


CONFIG = config_doc()
CONFIG_KEYS = sorted(FIELD_TYPES)


def _one_line(exc: BaseException, path: Path, field: str) -> str:
    text = str(exc)
    assert "\n" not in text, text
    assert text.startswith(f"{path}: "), text
    assert field in text, (field, text)
    return text


def _written(path: Path, doc: dict) -> Path:
    path.write_text(toml.dumps(doc), encoding="utf-8")
    return path


# ----------------------------------------------------------------------- library level

@PROPERTY
@given(data=st.data())
def test_a_fit_file_with_one_mistake_names_the_field(data):
    doc, field = data.draw(mistakes(FIT_FILE, FIT))
    with tempfile.TemporaryDirectory() as tmp:
        path = _written(Path(tmp) / "FIT.toml", doc)
        with pytest.raises(ValueError) as info:
            load_fit_spec(path)
        _one_line(info.value, path, field)


TRUTH = toml.read_toml(EXAMPLE / "truth.toml")


@PROPERTY
@given(data=st.data())
def test_a_truth_file_with_one_mistake_names_the_field(data):
    doc, field = data.draw(mistakes(TRUTH_FILE, TRUTH))
    with tempfile.TemporaryDirectory() as tmp:
        path = _written(Path(tmp) / "truth.toml", doc)
        fit = _written(Path(tmp) / "FIT.toml", {**FIT, "truth": "truth.toml"})
        with pytest.raises(ValueError) as info:
            load_fit_spec(fit)
        _one_line(info.value, path, field)


@PROPERTY
@given(data=st.data())
def test_a_sidecar_with_one_mistake_names_the_field(data):
    doc, field = data.draw(mistakes(SIDECAR, SIDE))
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy(EXAMPLE / "bench" / "A_free_decay.csv", tmp)
        path = _written(Path(tmp) / "A_free_decay.toml", doc)
        with pytest.raises(ValueError) as info:
            load_record(path)
        _one_line(info.value, path, field)


@st.composite
def config_mistakes(draw) -> tuple[dict, str]:
    what = draw(st.sampled_from(["type", "type", "unknown", "section"]))
    if what == "section":
        section = "zz_" + draw(st.text("abcdefgh", min_size=1, max_size=6))
        return {**CONFIG, section: {"x": 1.0}}, section
    key = draw(st.sampled_from(CONFIG_KEYS))
    section, name = key.split(".")
    if what == "unknown":
        name = "zz_" + draw(st.text("abcdefgh", min_size=1, max_size=6))
        return planted(CONFIG, (section, name), 1.0), f"{section}.{name}"
    return planted(CONFIG, (section, name), draw(wrong_values(field_kind(key)))), key


@PROPERTY
@given(mistake=config_mistakes())
def test_a_configuration_file_with_one_mistake_names_the_field(mistake):
    doc, field = mistake
    with tempfile.TemporaryDirectory() as tmp:
        path = _written(Path(tmp) / "robot.toml", doc)
        with pytest.raises(ValueError) as info:
            load_toml(path)
        _one_line(info.value, path, field)


SWEEP = {"name": "s", "description": "d", "preset": "paper", "fin": "T2",
         "fixed": {"run": {"duration": 6.0}}, "grid": {"drive": {"frequency": [1.5, 2.0]}}}


@st.composite
def sweep_mistakes(draw) -> tuple[dict, str]:
    """A mistake in the sweep file's own keys (its schema) or in a swept value (the field's
    kind), in the grid, the fixed table or a list of points."""
    if draw(st.booleans()):
        own = Table({k: v for k, v in SWEEP_FILE.fields.items() if k != "points"})
        return draw(mistakes(own, SWEEP))
    key = draw(st.sampled_from([k for k in CONFIG_KEYS if k not in ("run.duration",)]))
    section, name = key.split(".")
    bad = draw(wrong_values(field_kind(key)))
    where = draw(st.sampled_from(["grid", "fixed", "points"]))
    if where == "grid":
        good = getattr(getattr(Config(), section), name)
        return {**SWEEP, "grid": {section: {name: [good, bad]}}}, f"grid.{key}[2]"
    if where == "fixed":
        return planted(SWEEP, ("fixed", section, name), bad), f"fixed.{key}"
    doc = {k: v for k, v in SWEEP.items() if k != "grid"}
    doc["points"] = [{"drive": {"frequency": 1.5}}, {section: {name: bad}}]
    return doc, f"points[2].{key}"


@PROPERTY
@given(mistake=sweep_mistakes())
def test_a_sweep_file_with_one_mistake_names_the_field(mistake):
    doc, field = mistake
    with tempfile.TemporaryDirectory() as tmp:
        path = _written(Path(tmp) / "sweep.toml", doc)
        with pytest.raises(ValueError) as info:
            Sweep.from_toml(path)
        _one_line(info.value, path, field)


# ----------------------------------------------------------------------- the command line

def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def _refused(args: list[str], out: Path, field: str) -> None:
    """Run the CLI; assert exit 2, one error line naming ``field``, no traceback, and the
    output folder (a foldfin output holding an earlier file) byte-identical."""
    out.mkdir()
    (out / ".foldfin-output").write_text("foldfin\n")
    (out / "earlier.csv").write_text("a,b\n1,2\n")
    before = _snapshot(out)
    result = CliRunner().invoke(cli.app, args)
    assert result.exit_code == 2, (result.exit_code, result.output)
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    assert field in lines[0], (field, lines[0])
    assert "Traceback" not in result.output
    assert _snapshot(out) == before


@CLI_PROPERTY
@given(mistake=config_mistakes())
def test_simulate_refuses_a_bad_configuration_and_writes_nothing(mistake):
    doc, field = mistake
    with tempfile.TemporaryDirectory() as tmp:
        path = _written(Path(tmp) / "robot.toml", doc)
        _refused(["simulate", "--config", str(path), "--out", str(Path(tmp) / "out")],
                 Path(tmp) / "out", field)


@CLI_PROPERTY
@given(mistake=sweep_mistakes())
def test_sweep_refuses_a_bad_sweep_file_and_writes_nothing(mistake):
    doc, field = mistake
    with tempfile.TemporaryDirectory() as tmp:
        path = _written(Path(tmp) / "sweep.toml", doc)
        _refused(["sweep", str(path), "--out", str(Path(tmp) / "out"), "--no-progress"],
                 Path(tmp) / "out", field)


@CLI_PROPERTY
@given(data=st.data())
def test_identify_refuses_a_bad_fit_file_and_writes_nothing(data):
    doc, field = data.draw(mistakes(FIT_FILE, FIT))
    with tempfile.TemporaryDirectory() as tmp:
        path = _written(Path(tmp) / "FIT.toml", doc)
        _refused(["identify", str(path), "--out", str(Path(tmp) / "out")], Path(tmp) / "out",
                 field)


@pytest.mark.filterwarnings("ignore::foldfin.identification.record_load.UnpairedDataWarning")
@CLI_PROPERTY
@given(data=st.data())
def test_bench_table_refuses_a_bad_sidecar_and_writes_nothing(data):
    doc, field = data.draw(mistakes(SIDECAR, SIDE))
    with tempfile.TemporaryDirectory() as tmp:
        bench = Path(tmp) / "bench"
        shutil.copytree(EXAMPLE / "bench", bench)
        _written(bench / "A_free_decay.toml", doc)
        _refused(["bench-table", str(bench), "--out", str(Path(tmp) / "out")],
                 Path(tmp) / "out", field)


def _schema_paths(schema: Table, path: tuple = ()) -> set[str]:
    """Every field path a schema names (arrays of tables at their first item)."""
    out = set()
    for key, kind in schema.fields.items():
        out.add(dotted(path + (key,)))
        if isinstance(kind, Table):
            out |= _schema_paths(kind, path + (key,))
        if isinstance(kind, TableList):
            out |= _schema_paths(kind.table, path + (key, 0))
    return out


@pytest.mark.parametrize(("schema", "doc"), [(FIT_FILE, FIT), (SIDECAR, SIDE),
                                             (TRUTH_FILE, TRUTH)],
                         ids=["FIT.toml", "sidecar", "truth"])
def test_the_valid_documents_reach_every_field_of_their_schema(schema, doc):
    # a mistake can be planted only where the valid document leads: every field the schema
    # names (but free-form ones) must be reachable, or a new field would go untested
    reached = {dotted(p) for p, _ in leaves(schema, doc)}
    free = {dotted(p) for p, k in leaves(schema, {}) if isinstance(k, Anything)}
    missing = _schema_paths(schema) - reached - free - {"notes"}
    assert not missing, sorted(missing)


# ----------------------------------------------------------------------- video sidecars

TRACK_DOC = {
    "notes": "n",
    "tank": {"points_px": [[30.0, 441.0], [611.0, 452.0], [591.0, 58.0], [47.0, 39.0]],
             "points_m": [[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [0.0, 2.0]]},
    "camera": {"matrix": [[600.0, 0.0, 320.0], [0.0, 600.0, 240.0], [0.0, 0.0, 1.0]],
               "distortion": [-0.1, 0.01, 0.0, 0.0]},
    "homography": {"refine": False, "window_px": 5},
    "markers": {"dictionary": "DICT_4X4_50", "ids": [0, 1], "size_m": 0.07,
                "offsets_m": [[0.065, 0.0], [-0.065, 0.0]], "yaw_deg": [0.0, 0.0]},
    "led": {"colour": "red", "exposure_s": 0.0167, "region_px": [280, 260, 300, 280],
            "offset_s": 0.5},
    "smoothing": {"window_s": 0.3, "order": 2},
    "record": {"experiment": "e", "sensor": "s", "format": "csv", "max_gap_samples": 2},
    "conditions": {"fin": "A", "mode": "turn-left", "frequency_hz": 0.75},
}
PANEL_DOC = {
    "notes": "n", "kind": "load_deflection",
    "panel": {"pivot_px": [170.0, 196.0], "radius_px": [50.0, 150.0], "polarity": "dark",
              "zero_deg": 0.0},
    "load": {"frames": [[0, 10], [20, 30]], "force": [1.0, 2.0], "unit": "mN"},
    "bending": {"px_per_m": 5000.0, "tip_m": 0.039, "mid_m": 0.02, "band_px": 3.0,
                "reach_px": 30.0},
    "truth": {"et3_n_m": 0.0019},
    "record": {"experiment": "e", "sensor": "s", "format": "csv", "max_gap_samples": 2},
    "conditions": {"fin": "A", "soft_side": "positive", "lever_arm_m": 0.04},
}


@PROPERTY
@given(data=st.data())
def test_a_video_sidecar_with_one_mistake_names_the_field(data):
    from foldfin.video.spec import PANEL_FILE, TRACK_FILE, load_panel_spec, load_track_spec

    schema, doc, load = data.draw(st.sampled_from([(TRACK_FILE, TRACK_DOC, load_track_spec),
                                                   (PANEL_FILE, PANEL_DOC, load_panel_spec)]))
    bad, field = data.draw(mistakes(schema, doc))
    with tempfile.TemporaryDirectory() as tmp:
        load(_written(Path(tmp) / "good.toml", doc))  # the valid document loads
        path = _written(Path(tmp) / "VIDEO.toml", bad)
        with pytest.raises(ValueError) as info:
            load(path)
        _one_line(info.value, path, field)


# ----------------------------------------------------------------------- design and sensitivity

DESIGN_DOC = {
    "title": "t", "preset": "paper", "fin": "T2", "fixed": {"run": {"duration": 12.0}},
    "variable": [{"key": "panel.span", "low": 0.05, "high": 0.12, "log": False,
                  "integer": False},
                 {"key": "options.soft_side",
                  "choices": ["recovery-trailing", "power-trailing"]}],
    "scenarios": {"modes": ["straight"], "frequencies": [0.75]},
    "objective": [{"metric": "mean_speed_m_s", "goal": "max", "aggregate": "mean"}],
    "constraint": [{"metric": "input_power_w", "max": 0.1, "aggregate": "max"},
                   {"expression": "panel.tip_chord - 2 * panel.span", "min": -1.0,
                    "max": 0.0}],
    "algorithm": {"name": "nsga2", "population": 8, "budget": 16, "seed": 1},
}
SENS_DOC = {
    "title": "t", "preset": "paper", "fin": "T2", "fixed": {"run": {"duration": 12.0}},
    "parameter": [{"key": "fin_hydro.drag_coefficient", "low": 1.2, "high": 2.5,
                   "log": False}],
    "metric": [{"name": "mean_speed_m_s", "mode": "straight", "frequencies": [0.75]}],
    "method": {"name": "sobol", "samples": 8, "seed": 1, "confidence": 0.9,
               "resamples": 100},
}


TUNE_DOC = {
    "title": "t", "preset": "paper", "fin": "T2", "fixed": {"run": {"sample_rate": 20.0}},
    "controller": {"name": "heading-pid", "control_period": 0.1, "apply": "immediate",
                   "gains": {"ki": 0.0}},
    "gain": [{"name": "kp", "low": 0.2, "high": 2.0, "log": True, "start": 0.7}],
    "course": [{"title": "step", "time_limit": 5.0, "headings": [[0.0, 0.0], [0.5, 45.0]],
                "start": {"x": 0.0, "y": 0.0, "heading_deg": 0.0}}],
    "condition": [{"label": "T4 at 1.25 Hz", "fin": "T4", "frequency": 1.25,
                   "coefficients": {"C_d": 1.3}}],
    "objective": [{"metric": "settling_s", "goal": "min", "aggregate": "max"}],
    "algorithm": {"name": "nsga2", "population": 4, "budget": 8, "seed": 1},
}


def _study_files():
    from foldfin.control.tuning import TUNE_FILE, load_tune
    from foldfin.design.problem import DESIGN_FILE, load_design
    from foldfin.design.sensitivity import SENSITIVITY_FILE, load_sensitivity

    return [(DESIGN_FILE, DESIGN_DOC, load_design),
            (SENSITIVITY_FILE, SENS_DOC, load_sensitivity),
            (TUNE_FILE, TUNE_DOC, load_tune)]


@pytest.mark.parametrize("k", [0, 1], ids=["DESIGN.toml", "SENS.toml"])
def test_the_valid_study_documents_load_and_reach_every_field(k):
    schema, doc, load = _study_files()[k]
    with tempfile.TemporaryDirectory() as tmp:
        load(_written(Path(tmp) / "study.toml", doc))
    reached = {dotted(p) for p, _ in leaves(schema, doc)}
    free = {dotted(p) for p, kind in leaves(schema, {}) if isinstance(kind, Anything)}
    assert not _schema_paths(schema) - reached - free, sorted(_schema_paths(schema) - reached)


@PROPERTY
@given(data=st.data())
def test_a_design_sensitivity_or_tune_file_with_one_mistake_names_the_field(data):
    schema, doc, load = data.draw(st.sampled_from(_study_files()))
    bad, field = data.draw(mistakes(schema, doc))
    with tempfile.TemporaryDirectory() as tmp:
        path = _written(Path(tmp) / "study.toml", bad)
        with pytest.raises(ValueError) as info:
            load(path)
        _one_line(info.value, path, field)
