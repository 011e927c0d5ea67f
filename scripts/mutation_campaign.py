"""Plant one bug at a time in the code under test, and see which test catches it (tests that
a wrong model passes).

Usage::

    python scripts/mutation_campaign.py --list                     # every mutant, one a line
    python scripts/mutation_campaign.py --sample 80 --seed 1 --out docs/mutation_results.json
    python scripts/mutation_campaign.py --under control/ envs/ --sample 40 --out ctl.json
    python scripts/mutation_campaign.py --out docs/mutation_results.json --rerun survived
    python scripts/mutation_campaign.py --out docs/mutation_results.json --summary

What is mutated (``TARGETS``): the model code under test, ``src/foldfin/model/`` (the kernels,
``engine.py``, ``packing.py``, ``inertia.py``, ``scenario.py``, ``layout.py``),
``src/foldfin/metrics/``, ``src/foldfin/integrators/`` and ``simulation.py``; the controllers,
guidance, plant, run loop, scoring and courses of ``control/``; the tasks, env, vector env and
baselines of ``envs/``; ``design/`` (optimisation, problem, sensitivity); the trackers of
``video/`` (markers, panel, homography, LED, track, source); the fits, statistics, alignment,
bench, body, evaluation and record checks of ``identification/``. ``--under`` keeps the
targets whose path starts with one of its prefixes. Not mutated, on purpose:
``_generated_eom.py`` (written by ``scripts/derive_eom.py`` from ``derivation.py`` and compared
entry by entry with sympy's own expressions at random states in ``test_generated.py``: every
edit of it is caught there by construction, so it would only inflate the kill rate; a bug in
the *physics* of the derivation is what the reference checks), ``derivation.py`` (the
generator, needs sympy), ``reference.py`` / ``reference_forces.py`` (the oracle the engine
is checked against, not code under test), ``video/render.py`` and
``identification/synthetic.py`` (the synthetic footage and records the trackers and fits are
checked on: a bug there moves the truth with the measurement), the sidecar and record
schemas (``video/spec.py``, ``identification/record_format.py``, ``identification/spec.py``:
their refusals are the bad-file corpus's) and the reports and CLI (text, not numbers).

Each target runs its area's tests (``AREAS``, cheapest and the planted-bug tests first): the
model, metrics and integrators the subset ``FAST_TESTS``, the other packages their own test
folders (``tests/control``, ``tests/envs``, ...), ``simulation.py`` the tests that call
``simulate`` first (sizes, blow-ups, convergence, results, then the stepper, whose cache
test needs a model the earlier ones compiled: each mutant of it gets a fresh numba cache, so
the first failure must come early), then ``FAST_TESTS`` and the closed loop's tests.

Operators (AST, one change per mutant): ``+`` <-> ``-`` and ``*`` <-> ``/`` (binary and
augmented), ``<`` <-> ``>``, ``<=`` <-> ``>=``, ``==`` <-> ``!=``, a numeric constant negated
(an integer ``n`` also to ``n + 1``), ``sin`` <-> ``cos``, an index ``a[i]`` to ``a[i + 1]``
(off by one), and a term dropped (``a + b`` / ``a - b`` to ``a``; ``x += e`` / ``x -= e``
removed). Nothing inside a ``raise``, a string or a docstring is mutated (messages are not
the model). Each mutant is the original source with the one node's text replaced, so the
rest of the file is unchanged byte for byte.

How a mutant is run: the repository (without ``.git`` and caches) is copied once into a
work folder; for each mutant the one file is replaced there and restored afterwards
(``try/finally``; the real checkout is never touched). numba caches compiled code per source
file and does not notice a change in a file a compiled function merely calls, so a mutant of
a file that compiled code depends on (``COMPILED_DEPS``: the files with ``@njit`` and the
modules whose constants they fold in) runs with a fresh, empty ``NUMBA_CACHE_DIR``; a mutant
of plain Python code (metrics, scenario, inertia) reuses a warm cache of the unmutated code,
which it cannot change. The target's test subset (``AREAS``) runs with ``-x`` and
``-p no:cacheprovider``, without ``tests/simulation/test_goldens.py``; a mutant that
survives is then run against the goldens alone, and if they catch it it is recorded as
``golden_only`` (a golden file cannot tell a bug from a fix, so such a mutant counts as a
gap). A run longer than ``--timeout`` is ``timeout`` (counted as killed: the tests did not
pass).

Results: a JSON file (``--out``), one entry per mutant id (``file:line:col:operator``), with
its status, the first test that failed, the time and the diff line; a run resumes by skipping
the ids already there (``--rerun survived`` runs those again, after tests were added).
``EQUIVALENT`` (``docs/mutation_equivalent.json``) lists mutants shown to be equivalent, with
the reason; they are left out of the kill rate. The summary line is
``mutants=<n> killed=<k> survived=<s> equivalent=<e> golden_only=<g> timeout=<t>
kill_rate=<r>`` with ``r = (killed + timeout) / (n - equivalent)``.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import asdict, dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SRC = Path("src/foldfin")

TARGETS = (
    "model/kernels/actuation.py", "model/kernels/body_hydro.py", "model/kernels/joints.py",
    "model/kernels/morison.py", "model/engine.py", "model/packing.py", "model/inertia.py",
    "model/scenario.py", "model/layout.py",
    "metrics/performance.py", "metrics/signals.py",
    "integrators/driver.py", "integrators/solution.py", "integrators/tableau.py",
    "simulation.py",
    "control/controllers.py", "control/guidance.py", "control/plant.py", "control/run.py",
    "control/scoring.py", "control/course.py",
    "envs/tasks.py", "envs/env.py", "envs/vector.py", "envs/baselines.py",
    "design/optimize.py", "design/problem.py", "design/sensitivity.py",
    "video/markers.py", "video/panel.py", "video/homography.py", "video/led.py",
    "video/track.py", "video/source.py",
    "identification/swim.py", "identification/fit.py", "identification/fit_stats.py",
    "identification/fit_methods.py", "identification/align.py", "identification/bench.py",
    "identification/body.py", "identification/evaluate.py", "identification/record_load.py",
)
"""Mutated files, relative to ``src/foldfin``."""

COMPILED_DEPS = {
    "model/kernels/actuation.py", "model/kernels/body_hydro.py", "model/kernels/joints.py",
    "model/kernels/morison.py", "model/engine.py", "model/packing.py", "model/layout.py",
    "integrators/driver.py", "integrators/solution.py", "integrators/tableau.py",
    "simulation.py",
}
"""Targets that compiled code contains or folds constants from: their mutants need a fresh
numba cache (``tests`` of this script's classification: every ``@njit`` file, and the modules
the engine and the driver import names from)."""

FAST_TESTS = (
    "tests/model/test_reference_forces.py", "tests/model/test_kernels.py",
    "tests/model/test_layout.py", "tests/model/test_stroke.py",
    "tests/model/test_added_mass.py", "tests/model/test_generated.py",
    "tests/model/test_energy_balance.py", "tests/model/test_mirror.py",
    "tests/model/test_physics.py", "tests/model/test_conformance.py",
    "tests/metrics", "tests/integrators", "tests/simulation/test_convergence.py",
    "tests/result/test_result.py", "tests/simulation/test_sizes.py",
    "tests/model/test_planted_power.py",
)
"""The subset a mutant of the model, the metrics or the integrators runs, cheapest first
(``-x`` stops at the first failure)."""

AREAS = {
    "model/": FAST_TESTS, "metrics/": FAST_TESTS, "integrators/": FAST_TESTS,
    "model/inertia.py": (*FAST_TESTS, "tests/design/test_planted_design.py"),
    "simulation.py": tuple(dict.fromkeys((
        "tests/simulation/test_sizes.py", "tests/simulation/test_blowups.py",
        "tests/simulation/test_convergence.py", "tests/result/test_result.py",
        "tests/simulation/test_stepper.py", "tests/simulation/test_mutants_simulation.py",
        *FAST_TESTS,
        "tests/simulation/test_progress_neutral.py", "tests/control/test_closed_loop.py"))),
    "control/": ("tests/control/test_planted_control.py",
                 "tests/control/test_mutants_control.py", "tests/control/test_guidance.py",
                 "tests/control/test_controllers.py", "tests/control/test_protocol.py",
                 "tests/control/test_course.py", "tests/control/test_course_metrics.py",
                 "tests/control/test_plant_blowups.py", "tests/control/test_closed_loop.py",
                 "tests/envs/test_tasks.py"),
    "envs/": ("tests/envs/test_planted_envs.py", "tests/envs/test_mutants_envs.py",
              "tests/envs/test_tasks.py",
              "tests/envs/test_env.py", "tests/envs/test_vector.py",
              "tests/envs/test_baselines.py"),
    "design/": ("tests/design/test_planted_design.py", "tests/design/test_bad_input.py",
                "tests/design/test_mutants_design.py", "tests/design/test_problem.py",
                "tests/design/test_sensitivity.py", "tests/design/test_optimize.py"),
    "video/": ("tests/video/test_planted_video.py", "tests/video/test_mutants_video.py",
               "tests/video/test_homography.py",
               "tests/video/test_source.py", "tests/video/test_refine.py",
               "tests/video/test_led.py", "tests/video/test_panel.py",
               "tests/video/test_track.py"),
    "identification/": ("tests/identification/test_planted_identification.py",
                         "tests/identification/test_mutants_identification.py",
                         "tests/identification/test_swim.py",
                         "tests/identification/test_align.py",
                         "tests/identification/test_fit_stats.py",
                         "tests/identification/test_fit_methods.py",
                         "tests/identification/test_body.py",
                         "tests/identification/test_bench.py",
                         "tests/identification/test_record_load.py",
                         "tests/identification/test_record_values.py",
                         "tests/identification/test_fit.py"),
}
"""The tests a mutant runs, by the target's path: the longest key the path starts with. Each
area's own tests, the behaviour tests of its planted bugs (``test_planted*.py``) first."""


def tests_of(rel: str) -> tuple[str, ...]:
    """The test subset of the target ``rel`` (relative to ``src/foldfin``): :data:`AREAS`'
    entry of the longest key ``rel`` starts with."""
    keys = [k for k in AREAS if rel.startswith(k)]
    if not keys:
        raise KeyError(f"{rel}: no entry of AREAS covers it")
    return AREAS[max(keys, key=len)]


def union(subsets) -> tuple[str, ...]:
    """The tests of ``subsets`` in order, each once."""
    return tuple(dict.fromkeys(t for subset in subsets for t in subset))

GOLDENS = "tests/simulation/test_goldens.py"
KNOWN_FAILING = (
    "tests/studies/test_reproduce.py::test_quick_reproduction_runs_table_is_bitwise_unchanged",
    "tests/simulation/test_stepper.py::test_a_new_process_loads_the_model_from_the_cache",
)
"""Deselected everywhere: the first fails on this machine for a reason outside the model
(LAPACK's SVD in ``metrics.signals.fit_circle`` gives CPU-dependent last bits), being fixed on
main; the second checks numba's on-disk cache across processes, and in the campaign's copy
with its own ``NUMBA_CACHE_DIR`` the second process misses the cache (0 hits, 1 miss, on the
unmutated code), so it would fail every baseline that runs it."""

EQUIVALENT = ROOT / "docs" / "mutation_equivalent.json"


@dataclass
class Mutant:
    id: str
    file: str
    line: int
    col: int
    op: str
    before: str
    after: str


# --------------------------------------------------------------------------- enumeration

_BIN_SWAP = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult}
_CMP_SWAP = {ast.Lt: ast.Gt, ast.Gt: ast.Lt, ast.LtE: ast.GtE, ast.GtE: ast.LtE,
             ast.Eq: ast.NotEq, ast.NotEq: ast.Eq}


def _skipped_nodes(tree: ast.AST) -> set[int]:
    """ids of nodes never mutated: inside raise statements, strings, docstrings, decorators
    and annotations."""
    skip: set[int] = set()

    def mark(node):
        for sub in ast.walk(node):
            skip.add(id(sub))

    for node in ast.walk(tree):
        if isinstance(node, (ast.Raise, ast.JoinedStr)):
            mark(node)
        if isinstance(node, (ast.FunctionDef, ast.ClassDef, ast.Module)):
            body = getattr(node, "body", [])
            if body and isinstance(body[0], ast.Expr) and isinstance(
                    getattr(body[0], "value", None), ast.Constant):
                mark(body[0])
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            for dec in node.decorator_list:
                mark(dec)
        if isinstance(node, ast.FunctionDef):
            if node.returns is not None:
                mark(node.returns)
            for arg in node.args.args + node.args.kwonlyargs:
                if arg.annotation is not None:
                    mark(arg.annotation)
        if isinstance(node, ast.AnnAssign):
            mark(node.annotation)
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
            mark(node)  # attribute docstrings
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and \
                node.func.id in ("print", "warn"):
            mark(node)
    return skip


def _candidates(tree: ast.AST):
    """(node, operator name, replacement node or None for 'drop statement') of every site."""
    skip = _skipped_nodes(tree)
    import copy

    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.BinOp) and type(node.op) in _BIN_SWAP:
            new = copy.deepcopy(node)
            new.op = _BIN_SWAP[type(node.op)]()
            yield node, f"{type(node.op).__name__}->{type(new.op).__name__}", new
            if isinstance(node.op, (ast.Add, ast.Sub)):
                yield node, "drop-term", copy.deepcopy(node.left)
        elif isinstance(node, ast.AugAssign) and type(node.op) in _BIN_SWAP:
            new = copy.deepcopy(node)
            new.op = _BIN_SWAP[type(node.op)]()
            yield node, f"aug-{type(node.op).__name__}->{type(new.op).__name__}", new
            if isinstance(node.op, (ast.Add, ast.Sub)):
                yield node, "drop-statement", None
        elif isinstance(node, ast.Compare) and len(node.ops) == 1 and \
                type(node.ops[0]) in _CMP_SWAP:
            new = copy.deepcopy(node)
            new.ops = [_CMP_SWAP[type(node.ops[0])]()]
            yield node, f"{type(node.ops[0]).__name__}->{type(new.ops[0]).__name__}", new
        elif isinstance(node, ast.Constant) and type(node.value) in (int, float) and \
                not isinstance(node.value, bool) and node.value != 0:
            yield node, "negate-constant", ast.UnaryOp(ast.USub(), copy.deepcopy(node))
            if type(node.value) is int:
                yield node, "constant+1", ast.Constant(node.value + 1)
        elif isinstance(node, ast.Attribute) and node.attr in ("sin", "cos"):
            new = copy.deepcopy(node)
            new.attr = "cos" if node.attr == "sin" else "sin"
            yield node, f"{node.attr}->{new.attr}", new
        elif isinstance(node, ast.Subscript) and not isinstance(node.slice, (ast.Slice,
                                                                            ast.Tuple)) \
                and isinstance(node.ctx, ast.Load) and not (
                    isinstance(node.slice, ast.Constant) and isinstance(node.slice.value, str)):
            # (a string key plus one is a TypeError at import, not a bug a test must find)
            new = copy.deepcopy(node)
            new.slice = ast.BinOp(copy.deepcopy(node.slice), ast.Add(), ast.Constant(1))
            yield node, "index+1", new


def _offset(lines: list[str], line: int, col: int) -> int:
    """Character offset of (1-based line, utf-8 byte col) in the joined text."""
    before = sum(len(x) for x in lines[:line - 1])
    return before + len(lines[line - 1].encode()[:col].decode())


def mutated_source(source: str, node: ast.AST, replacement: ast.AST | None) -> str:
    lines = source.splitlines(keepends=True)
    start = _offset(lines, node.lineno, node.col_offset)
    end = _offset(lines, node.end_lineno, node.end_col_offset)
    text = "pass" if replacement is None else f"({ast.unparse(replacement)})"
    return source[:start] + text + source[end:]


def enumerate_mutants(root: Path = ROOT, under: tuple[str, ...] = ()
                      ) -> list[tuple[Mutant, str]]:
    """Every mutant of every target (of those whose path starts with one of ``under``, if
    given), with its mutated source (equivalent-by-AST ones and ones that do not compile are
    left out)."""
    out = []
    for rel in TARGETS:
        if under and not rel.startswith(under):
            continue
        path = root / SRC / rel
        source = path.read_text()
        tree = ast.parse(source)
        original = ast.dump(tree)
        seen: dict[str, int] = {}
        for node, op, replacement in _candidates(tree):
            try:
                new = mutated_source(source, node, replacement)
                if ast.dump(ast.parse(new)) == original:
                    continue
            except SyntaxError:
                continue
            base = f"{rel}:{node.lineno}:{node.col_offset}:{op}"
            seen[base] = seen.get(base, 0) + 1
            mid = base if seen[base] == 1 else f"{base}#{seen[base]}"
            before = ast.get_source_segment(source, node) or ""
            after = "pass" if replacement is None else ast.unparse(replacement)
            out.append((Mutant(mid, rel, node.lineno, node.col_offset, op,
                               " ".join(before.split())[:120], " ".join(after.split())[:120]),
                        new))
    return out


# --------------------------------------------------------------------------- running

def _copy_repo(dest: Path) -> None:
    ignore = shutil.ignore_patterns(".git", ".venv", "__pycache__", "*.nbi", "*.nbc",
                                    ".pytest_cache", ".ruff_cache", "*.egg-info", "out",
                                    "benchmarks")
    shutil.copytree(ROOT, dest, ignore=ignore, dirs_exist_ok=False, copy_function=shutil.copy2)


def _pytest(work: Path, tests: list[str], cache: str, timeout: float,
            deselect: tuple[str, ...] = ()) -> tuple[str, str | None, float, str]:
    """('passed' | 'failed' | 'timeout', first failing test, seconds, output tail)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(work / "src"),
               PYTHONDONTWRITEBYTECODE="1")
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-n", "0",
           "-rfE", "--no-header", *tests]
    for d in deselect:
        cmd += ["--deselect", d]
    t0 = time.monotonic()
    try:
        proc = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True,
                              timeout=timeout, start_new_session=True)
    except subprocess.TimeoutExpired as exc:
        out = exc.stdout or ""
        if isinstance(out, bytes):
            out = out.decode(errors="replace")
        return "timeout", None, time.monotonic() - t0, out[-2000:]
    seconds = time.monotonic() - t0
    out = proc.stdout + proc.stderr
    if proc.returncode == 0:
        return "passed", None, seconds, out[-500:]
    m = re.search(r"^(?:FAILED|ERROR) (\S+)", out, re.MULTILINE)
    return "failed", m.group(1) if m else f"exit {proc.returncode}", seconds, out[-2000:]


def run_mutant(work: Path, mutant: Mutant, source: str, warm_cache: str, timeout: float
               ) -> dict:
    path = work / SRC / mutant.file
    original = path.read_bytes()
    stat = path.stat()
    fresh = mutant.file in COMPILED_DEPS
    cache = tempfile.mkdtemp(prefix="numba-mutant-") if fresh else warm_cache
    try:
        path.write_text(source)
        status, test, seconds, tail = _pytest(work, present(work, tests_of(mutant.file)),
                                              cache, timeout, KNOWN_FAILING)
        result = {"status": "killed" if status == "failed" else status, "killed_by": test,
                  "seconds": round(seconds, 1), "fresh_cache": fresh}
        if status == "passed":
            g_status, g_test, g_seconds, _ = _pytest(work, [GOLDENS], cache, timeout,
                                                     KNOWN_FAILING)
            result["seconds"] = round(seconds + g_seconds, 1)
            result["status"] = "golden_only" if g_status != "passed" else "survived"
            result["killed_by"] = g_test
        elif status == "failed":
            result["tail"] = tail[-600:]
        return result
    finally:
        path.write_bytes(original)
        os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))  # the warm cache's stamp
        if fresh:
            shutil.rmtree(cache, ignore_errors=True)


def stratified_sample(mutants: list, n: int, seed: int) -> list:
    """``n`` mutants drawn file by file in turn (each file's mutants shuffled by ``seed``), so
    that a small kernel file is sampled as often as the 500 Butcher-table constants of
    ``tableau.py``; the same ``seed`` and ``n`` give the same mutants."""
    rng = random.Random(seed)
    by_file: dict[str, list] = {}
    for m in mutants:
        by_file.setdefault(m[0].file, []).append(m)
    for group in by_file.values():
        rng.shuffle(group)
    order = list(by_file)
    rng.shuffle(order)
    chosen: list = []
    while len(chosen) < n and any(by_file.values()):
        for f in order:
            if by_file[f] and len(chosen) < n:
                chosen.append(by_file[f].pop())
    return chosen


def present(work: Path, tests: tuple[str, ...]) -> list[str]:
    """The entries of ``tests`` that exist in ``work`` (the subset names tests to come)."""
    return [t for t in tests if (work / t).exists()]


def summary(results: dict, equivalent: dict, valid: set[str] | None = None) -> str:
    """The summary line over the entries whose id the current enumeration still produces
    (``valid``; an operator that was since refined may have dropped some)."""
    entries = {k: e for k, e in results.get("mutants", {}).items()
               if valid is None or k in valid}
    n = len(entries)
    count = {s: sum(1 for e in entries.values() if e["status"] == s)
             for s in ("killed", "survived", "golden_only", "timeout")}
    eq = sum(1 for k, e in entries.items() if k in equivalent and e["status"] != "killed")
    denominator = n - eq
    rate = (count["killed"] + count["timeout"]) / denominator if denominator else float("nan")
    survived = sum(1 for k, e in entries.items() if e["status"] == "survived"
                   and k not in equivalent)
    times = [e["seconds"] for e in entries.values()]
    mean = sum(times) / len(times) if times else float("nan")
    return (f"mutants={n} killed={count['killed']} survived={survived} equivalent={eq} "
            f"golden_only={count['golden_only']} timeout={count['timeout']} "
            f"kill_rate={rate:.3f} mean_seconds={mean:.1f}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--list", action="store_true", help="list every mutant and exit")
    ap.add_argument("--sample", type=int, default=0,
                    help="run a random sample of N mutants, stratified by file")
    ap.add_argument("--seed", type=int, default=0, help="seed of the sample")
    ap.add_argument("--only", nargs="*", default=(), help="run these mutant ids")
    ap.add_argument("--under", nargs="*", default=(),
                    help="only the targets whose path (relative to src/foldfin) starts with "
                         "one of these, e.g. control/ envs/ simulation.py")
    ap.add_argument("--rerun", choices=("survived", "golden_only", "all"),
                    help="run again the mutants of the results file with this status")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "mutation_results.json")
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per test run")
    ap.add_argument("--summary", action="store_true", help="print the summary and exit")
    ap.add_argument("--jobs", type=int, default=1,
                    help="mutants run at once, each in its own copy (one per core)")
    args = ap.parse_args(argv)

    mutants = enumerate_mutants(under=tuple(args.under))
    equivalent = json.loads(EQUIVALENT.read_text()) if EQUIVALENT.exists() else {}
    if args.list:
        for m, _ in mutants:
            print(f"{m.id}\t{m.before}  ->  {m.after}")
        print(f"{len(mutants)} mutants")
        return 0
    results = json.loads(args.out.read_text()) if args.out.exists() else {"mutants": {}}
    if args.summary:
        print(summary(results, equivalent, {m.id for m, _ in mutants}))
        return 0
    by_id = {m.id: (m, s) for m, s in mutants}
    if args.only:
        chosen = [by_id[i] for i in args.only]
    elif args.rerun:
        chosen = [by_id[k] for k, e in results["mutants"].items()
                  if k in by_id and (args.rerun == "all" or e["status"] == args.rerun)]
    else:
        chosen = stratified_sample(mutants, args.sample, args.seed) if args.sample \
            else list(mutants)
        chosen = [c for c in chosen if c[0].id not in results["mutants"]]
    print(f"{len(chosen)} mutants to run (of {len(mutants)}) with {args.jobs} job(s)",
          flush=True)
    # the unmutated code must pass every subset a chosen mutant runs
    baseline = union(tests_of(m.file) for m, _ in chosen)
    lock = threading.Lock()
    todo = list(reversed(chosen))
    done = [0]

    def worker(k: int, tmp: Path) -> None:
        work = tmp / f"repo-{k}"  # each job its own copy, and its own warm cache (numba's
        _copy_repo(work)          # cache is keyed on the source files' paths)
        warm = str(tmp / f"numba-warm-{k}")
        status, _, seconds, tail = _pytest(work, present(work, baseline), warm,
                                           args.timeout * 2, KNOWN_FAILING)
        with lock:
            print(f"job {k}: baseline (unmutated, fresh cache) {status} in {seconds:.0f} s",
                  flush=True)
            if status != "passed":
                print(tail, flush=True)
                todo.clear()
                return
            meta = results.setdefault("meta", {})
            meta.update({"targets": list(TARGETS), "tests": present(work, baseline),
                         "baseline_seconds": round(seconds, 1)})
            if args.sample:
                meta["seed"] = args.seed
        while True:
            with lock:
                if not todo:
                    return
                m, source = todo.pop()
            r = run_mutant(work, m, source, warm, args.timeout)
            with lock:
                results["mutants"][m.id] = {**asdict(m), **r}
                args.out.parent.mkdir(parents=True, exist_ok=True)
                tmp_out = args.out.with_suffix(".tmp")
                tmp_out.write_text(json.dumps(results, indent=1, sort_keys=True) + "\n")
                tmp_out.replace(args.out)
                done[0] += 1
                print(f"[{done[0]}/{len(chosen)}] {r['status']:11s} {r['seconds']:6.1f}s "
                      f"{m.id}  ({m.before} -> {m.after})  {r.get('killed_by') or ''}",
                      flush=True)

    with tempfile.TemporaryDirectory(prefix="foldfin-mutation-") as tmp:
        threads = [threading.Thread(target=worker, args=(k, Path(tmp)))
                   for k in range(args.jobs)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
    print(summary(results, equivalent, {m.id for m, _ in mutants}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
