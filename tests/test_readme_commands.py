"""Every shell command of the README and docs/*.md that goes through ./rtsss.sh runs as written and exits 0
(the Python blocks: tests/test_doc_snippets.py). Each code block runs in order, in a fresh directory that holds
a copy of examples/ and the bare mesh `model.ply` the README renders; `./rtsss.sh` is this clone's. Left out:
`./rtsss.sh test` (the suite itself), lines that chain other programs (`&&`, pipes: installation steps) and,
without a GPU, commands with `--device cuda`."""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
from pathlib import Path

import pytest

from rtsss import _core

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
HAS_GPU = _core.cuda_available()[0]


def command_blocks():
    out = []
    for doc in DOCS:
        for i, m in enumerate(re.finditer(r"^```sh\n(.*?)^```", doc.read_text(), re.S | re.M)):
            lines = [ln.split("  #")[0].strip() for ln in m.group(1).splitlines()]
            cmds = [ln for ln in lines if ln.startswith("./rtsss.sh") and not re.search(r"&&|\|\||[|;>]", ln)]
            if cmds:
                out.append(pytest.param(cmds, id=f"{doc.relative_to(ROOT)}#{i}"))
    return out


BLOCKS = command_blocks()


def test_the_readme_has_its_commands():
    readme = [p for p in BLOCKS if p.id.startswith("README.md")]
    assert sum(len(p.values[0]) for p in readme) >= 10


@pytest.mark.parametrize("cmds", BLOCKS)
def test_commands_run_as_written(cmds, tmp_path):
    trimesh = pytest.importorskip("trimesh")
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    trimesh.creation.icosphere(subdivisions=3, radius=0.1).export(tmp_path / "model.ply")
    env = dict(os.environ, RTSSS_VENV=os.environ.get("RTSSS_VENV", str(ROOT / ".venv")))
    ran = 0
    for cmd in cmds:
        argv = shlex.split(cmd)
        if argv[1:2] == ["test"] or ("--device" in argv and "cuda" in argv and not HAS_GPU):
            continue
        r = subprocess.run([str(ROOT / "rtsss.sh"), *argv[1:]], cwd=tmp_path, env=env, capture_output=True,
                           text=True, timeout=300)
        assert r.returncode == 0, f"{cmd}\n{r.stderr[-2000:]}"
        assert "Traceback" not in r.stderr, cmd
        ran += 1
    assert ran or not HAS_GPU
