"""rtsss.render(progress=True): a progress bar through tqdm.auto (issue 12)."""

import pytest

from rtsss import render
from rtsss.default_scene import default_scene

from cli_util import block_imports


def scene(w, h):
    s = default_scene()
    s.width, s.height = w, h
    return s


def test_progress_true_draws_a_tqdm_bar(monkeypatch, capsys):
    """A tqdm.auto bar; without tqdm, one clear error before rendering."""
    pytest.importorskip("tqdm")
    r = render(scene(16, 16), spp=3, progress=True)
    assert r.spp == 3 and "rtsss" in capsys.readouterr().err
    block_imports(monkeypatch, "tqdm")
    with pytest.raises(ImportError, match="pip install tqdm"):
        render(scene(8, 8), spp=1, progress=True)
