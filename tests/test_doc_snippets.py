"""Every Python block of the README and docs/*.md runs as written, and the C++
walkthrough of docs/library.md §5 compiles and runs (the other C++ blocks
of library.md are reference listings of declarations, not programs).

Each block runs in a fresh process whose working directory stands for the
repository root: a temporary directory holding a copy of examples/, the
shipped files the blocks read, at the paths they have from the root, and
nothing else (no stand-in scene: a block that reads a file the repository
does not ship fails). A block writes its outputs under out/ there, never
into the repository; a file it leaves anywhere else fails the test. A block
that raises, or prints a traceback, fails; so does a doc that loses its
blocks.

Mutation check (run by hand): with docs/scene.md's first block loading
"scene.json" again, test_block_runs[docs/scene.md#0] fails (FileNotFoundError);
with docs/renderer.md's EXR written to "result.exr", test_block_runs[docs/renderer.md#3]
fails on the stray file.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def blocks():
    out = []
    for doc in DOCS:
        for i, m in enumerate(re.finditer(r"^```python\n(.*?)^```", doc.read_text(), re.S | re.M)):
            out.append(pytest.param(m.group(1), id=f"{doc.relative_to(ROOT)}#{i}"))
    return out


BLOCKS = blocks()


def test_the_docs_have_python_blocks():
    assert len(BLOCKS) >= 3  # README's taste of the API and scene.md's two


@pytest.mark.parametrize("code", BLOCKS)
def test_block_runs(code, tmp_path):
    first = code.splitlines()[0] if code else ""
    if first.startswith("# needs: "):  # a block that needs an optional module: skipped without it
        import importlib.util
        for module in first[len("# needs: "):].split(","):
            if importlib.util.find_spec(module.strip()) is None:
                pytest.skip(f"needs {module.strip()}, not installed")
    shutil.copytree(ROOT / "examples", tmp_path / "examples")   # the shipped examples, as from the repository root
    shipped = sorted(str(p.relative_to(tmp_path)) for p in (tmp_path / "examples").rglob("*"))
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stdout[-2000:] + r.stderr[-4000:]
    stray = sorted(p.name for p in tmp_path.iterdir() if p.name not in ("examples", "out"))
    assert not stray, f"the block wrote {stray} beside out/ (a reader running it from the root would find them there)"
    now = sorted(str(p.relative_to(tmp_path)) for p in (tmp_path / "examples").rglob("*")
                 if "__pycache__" not in p.parts)
    assert now == [x for x in shipped if "__pycache__" not in x], \
        f"the block wrote into examples/: {sorted(set(now) - set(shipped))}"


# The library walkthrough (docs/library.md §5): its C++ blocks, in order, are
# one shading routine. They are compiled together inside a function, with the
# engine their comments mark (ENGINE) stubbed the way the section's
# placeholder block declares it.
ENGINE = """
#include <cmath>
using namespace rtsss;
struct Ray { Vec3 o, d; float t_min, t_max; };
struct Hit { Vec3 p; Vec3 ng; Vec3 ns; float t; };
struct LightSample { Vec3 wi; Spectrum Li; float pdf; bool valid; };
struct Engine {
    int trace_all(Ray, int, Hit*, int) { return 0; }
    bool trace_same_object(Ray, int, Hit&) { return false; }
    LightSample sample_light(Vec3, Vec3, Pcg32&) { return {Vec3(0.f, 0.f, 1.f), Spectrum(1.f), 1.f, true}; }
};
inline Vec3 offset_below(Vec3 p, Vec3 ng) { return p - ng * 1e-4f; }
"""


def test_library_walkthrough_compiles(tmp_path):
    import shutil
    cxx = shutil.which("g++")
    if cxx is None:
        pytest.skip("g++ not found")
    text = (ROOT / "docs" / "library.md").read_text()
    part = text[text.index("\n## 5."):]
    part = part[:part.find("\n## ", 5)] if part.find("\n## ", 5) > 0 else part
    code = [m.group(1) for m in re.finditer(r"^```cpp\n(.*?)^```", part, re.S | re.M)
            if not m.group(1).startswith("// ---- ENGINE (placeholders")]  # declares the stub below
    assert len(code) >= 5, "the walkthrough lost its blocks"
    body = "\n".join(code)
    head = "\n".join(ln for ln in body.splitlines() if ln.startswith("#include") or ln.startswith("using namespace"))
    rest = "\n".join(ln for ln in body.splitlines() if not (ln.startswith("#include") or ln.startswith("using namespace")))
    src = (head + ENGINE + "Spectrum shade(Engine& engine, Vec3 p, Vec3 ng, Vec3 ns, Vec3 wo, int material_id, "
           "int object_id, Pcg32& rng) {\n" + rest + "\nreturn L_sss;\n}\n"
           "int main() { Engine e; Pcg32 rng; Spectrum L = shade(e, Vec3(0.f), Vec3(0.f, 0.f, 1.f), "
           "Vec3(0.f, 0.f, 1.f), Vec3(0.f, 0.f, 1.f), 0, 0, rng); return is_finite(L) ? 0 : 1; }\n")
    f = tmp_path / "walkthrough.cpp"
    f.write_text(src)
    # (kMaxProbeHits is the SDK's own, rtsss/probe.h: a review found the walk-through used it undeclared)
    r = subprocess.run([cxx, "-std=c++17", "-Wall", "-Wextra", "-Werror", f"-I{ROOT / 'include'}", str(f), "-o",
                        str(tmp_path / "w")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-4000:]
    assert subprocess.run([str(tmp_path / "w")]).returncode == 0


def test_every_example_scene_renders():
    """examples/*.json and *.glb load without a warning and render (tiny, a few samples) with every
    integrator."""
    from rtsss import load_scene, render
    files = sorted((ROOT / "examples").glob("*.json")) + sorted((ROOT / "examples").glob("*.glb"))
    assert len(files) >= 4
    for f in files:
        scene = load_scene(f)
        assert not scene.warnings, (f.name, scene.warnings)
        scene.set_film(16, 16, 1)
        for integrator in ("rtsss", "randomwalk", "path"):
            r = render(scene, spp=1, integrator=integrator)
            assert r.color.shape == (16, 16, 3) and r.color.mean() > 0
