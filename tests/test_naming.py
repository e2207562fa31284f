"""One naming scheme for samplers, densities and evaluators (include/rtsss/rtsss.h):
sample_X draws from X, pdf_X is that sampler's density, eval_X evaluates X.
The names before 0.2 still work, in C++ and Python, with a deprecation warning."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from rtsss import lib

ROOT = Path(__file__).resolve().parents[1]
NOUN_FIRST = re.compile(r"^(?!invert_)[a-z0-9_]+_(sample|pdf|eval)(_[a-z0-9_]+)?$")  # invert_X_sample: pbrt's


def sdk_functions():
    text = "\n".join(p.read_text() for p in (ROOT / "include" / "rtsss").glob("*.h") if p.name != "deprecated.h")
    return set(re.findall(r"RTSSS_FN\s+[\w:<>]+\s+\**(\w+)\(", text))


def test_sdk_and_python_names_follow_the_scheme():
    bad = sorted(n for n in sdk_functions() | set(lib.__all__) if NOUN_FIRST.match(n))
    assert not bad, f"noun-first sampler/pdf/eval names (use sample_X / pdf_X / eval_X): {bad}"


def test_every_old_name_forwards_with_a_warning():
    for old, new in lib.RENAMED.items():
        if not hasattr(lib, new):
            continue  # C++ only
        alias = getattr(lib, old)
        assert alias.__wrapped__ is getattr(lib, new) and old not in lib.__all__
    with pytest.warns(DeprecationWarning, match="hg_sample is deprecated: it is now rtsss.lib.sample_hg"):
        a = lib.hg_sample(np.array([0.0, 0.0, 1.0]), 0.3, 0.2, 0.7)
    b = lib.sample_hg(np.array([0.0, 0.0, 1.0]), 0.3, 0.2, 0.7)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert sdk_functions() >= set(lib.RENAMED.values()) - {"eval_ggx_conductor", "sample_ggx_visible_normal"}


@pytest.mark.skipif(shutil.which("g++") is None, reason="g++ not found")
def test_cpp_old_names_forward_with_a_warning(tmp_path):
    calls = "\n".join(f"    (void)&rtsss::{new};" for new in lib.RENAMED.values()
                      if new not in ("eval_ggx_conductor", "sample_ggx_visible_normal"))
    src = tmp_path / "old.cpp"
    src.write_text("#include <rtsss/rtsss.h>\nint main() {\n" + calls + "\n"
                   "    const rtsss::Vec3 d = rtsss::hg_sample(rtsss::Vec3(0, 0, 1), 0.3f, 0.2f, 0.7f);\n"
                   "    const rtsss::Vec3 e = rtsss::sample_hg(rtsss::Vec3(0, 0, 1), 0.3f, 0.2f, 0.7f);\n"
                   "    return d.x == e.x && d.y == e.y && d.z == e.z ? 0 : 1;\n}\n")
    exe = tmp_path / "old"
    r = subprocess.run(["g++", "-std=c++17", "-Wall", f"-I{ROOT / 'include'}", str(src), "-o", str(exe)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "hg_sample is now sample_hg" in r.stderr
    assert subprocess.run([str(exe)]).returncode == 0
