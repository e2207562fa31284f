"""The fuzzing harness (tests/fuzz/fuzz.py) as a CI smoke run: a few hundred
mutants of the scene JSON and of the mesh and image files it reads, each read
and rendered in a watched worker process, with a fresh seed (printed, and
replayable with RTSSS_TEST_SEED). No mutant may crash, hang, give a traceback
or render a NaN/Inf layer. The long runs are in bench/RESULTS.md.

Mutation check: before the envmap rotation was reduced (scene.py, scene_input.cpp) and Embree's rays guarded
(embree_tracer.cpp), a campaign of 3000 mutants (seed 2) found the SIGABRT of a rotation of 1.7e38 degrees and
saved its scene; the harness's own classification is tested below on planted findings."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent / "fuzz"))
import fuzz  # noqa: E402


def test_smoke_run_finds_nothing(rng, tmp_path):
    seed = int(rng.integers(2**31))
    c = fuzz.campaign(n_scenes=300, n_files=120, seed=seed, workers=2, timeout=120, out=tmp_path,
                      minimise_findings=False, log=print)
    print({k: v for k, v in c.items() if k != "findings"})
    assert c["findings"] == [], (seed, c["findings"][:3])
    assert c["ok"] > 30 and c["error"] > 30   # both outcomes reached: the mutants are neither all valid nor all junk


def test_the_harness_reports_each_kind_of_finding(tmp_path):
    """Planted: a worker that aborts, one that hangs, an unexpected exception; then a normal mutant."""
    fuzz.write_inputs(tmp_path, np.random.default_rng(0))
    ok = tmp_path / "ok"
    ok.mkdir()
    for f in fuzz.INPUT_FILES:
        (ok / f).write_bytes((tmp_path / f).read_bytes())
    (ok / "scene.json").write_text(json.dumps(fuzz.base_scene()))
    assert fuzz._run_one(str(ok), "path")[0] == "ok"
    pool = fuzz.Pool(1, timeout=3)
    try:
        got = dict((k, o) for k, o, _ in pool.run([("abort", "::abort::", "path"), ("hang", "::hang::", "path"),
                                                   ("raise", "::raise::", "path"), ("fine", str(ok), "path")]))
    finally:
        pool.close()
    assert got == {"abort": "crash", "hang": "hang", "raise": "traceback", "fine": "ok"}
