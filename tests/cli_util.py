"""Shared helpers of the tests that need no trimesh: the command line in a subprocess, examples/scene.json with a
smaller film, and an import that fails as on a machine without a package."""

import builtins
import json
import subprocess
import sys
from pathlib import Path


EXAMPLE_SCENE = Path(__file__).resolve().parents[1] / "examples" / "scene.json"


def example_scene_file(tmp_path, width, height=None):
    """examples/scene.json with a width x height film (height defaults to width), written to tmp_path/s.json."""
    d = json.loads(EXAMPLE_SCENE.read_text())
    d["film"].update(width=width, height=width if height is None else height)
    f = tmp_path / "s.json"
    f.write_text(json.dumps(d))
    return f


def block_imports(monkeypatch, *names):
    """`import NAME` (or NAME.anything) raises ImportError from now on, until monkeypatch undoes it."""
    real = builtins.__import__

    def importer(name, *args, **kwargs):
        if any(name == n or name.startswith(n + ".") for n in names):
            raise ImportError(f"No module named {name!r}")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", importer)


def run_cli(*args, cwd=None, **kwargs):
    """``python -m rtsss.cli ARGS`` in a subprocess (the test's interpreter)."""
    return subprocess.run([sys.executable, "-m", "rtsss.cli", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=300, **kwargs)
