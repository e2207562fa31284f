"""rtsss.render(progress=True): a progress bar through tqdm.auto (issue 12)."""

import builtins

import pytest

from rtsss import render
from rtsss.default_scene import default_scene


def scene(w, h):
    s = default_scene()
    s.width, s.height = w, h
    return s


def test_progress_true_draws_a_tqdm_bar(monkeypatch, capsys):
    """A tqdm.auto bar; without tqdm, one clear error before rendering."""
    pytest.importorskip("tqdm")
    r = render(scene(16, 16), spp=3, progress=True)
    assert r.spp == 3 and "rtsss" in capsys.readouterr().err
    real_import = builtins.__import__

    def no_tqdm(name, *a, **k):
        if name.startswith("tqdm"):
            raise ImportError("No module named 'tqdm'")
        return real_import(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_tqdm)
    with pytest.raises(ImportError, match="pip install tqdm"):
        render(scene(8, 8), spp=1, progress=True)
