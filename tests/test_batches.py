"""Batches of one render and their merge (rtsss.batches, docs/farm.md; issue 14): disjoint pass ranges that
merge to the bit wherever they ran, and to the full render up to float rounding; clear refusals."""

import json

import numpy as np
import pytest

from rtsss import imageio, load_scene, render
from rtsss.batches import batch_metadata, batch_range, merge, parse_batch

from cli_util import example_scene_file, run_cli



def small(tmp_path):
    return example_scene_file(tmp_path, 24, 16)


def test_batch_ranges_are_disjoint_and_cover_the_render(rng):
    for _ in range(200):
        spp = int(rng.integers(1, 500))
        n = int(rng.integers(1, spp + 1))
        ranges = [batch_range(k, n, spp) for k in range(n)]
        assert all(c >= 1 for _, c in ranges)
        assert [f for f, _ in ranges] == list(np.cumsum([0] + [c for _, c in ranges[:-1]]))
        assert sum(c for _, c in ranges) == spp


def test_merge_is_exact_wherever_the_batches_ran(tmp_path):
    """Three batches rendered by the CLI in separate processes with 1, 2 and 3 threads merge to the bit to
    the same three rendered in this process; and to the one 10-spp render up to float rounding."""
    f = small(tmp_path)
    for k in range(3):
        r = run_cli("render", f, "--spp", 10, "--seed", 5, "--batch", f"{k}/3", "--threads", k + 1, "-o",
                tmp_path / f"b{k}.exr")
        assert r.returncode == 0, r.stderr
    assert run_cli("merge", *[tmp_path / f"b{k}.exr" for k in (2, 0, 1)], "-o", tmp_path / "m.exr").returncode == 0
    scene = load_scene(f)
    mine = tmp_path / "mine"
    mine.mkdir()
    for k in range(3):
        first, count = batch_range(k, 3, 10)
        res = render(scene, spp=count, seed=5, first_pass=first)
        imageio.write_exr(mine / f"b{k}.exr", res.aovs, metadata=batch_metadata(res, k, 3, 10, scene.to_core()))
    here, _ = merge([mine / f"b{k}.exr" for k in range(3)])
    merged = imageio.read_exr(tmp_path / "m.exr")
    assert set(here) == set(merged)
    for name in here:
        assert np.array_equal(here[name], merged[name]), name
    full = render(scene, spp=10, seed=5)
    for name in ("color", "albedo", "depth", "diffusion"):
        assert np.allclose(merged[name], full.aovs[name], rtol=1e-6, atol=1e-7), name
    meta = imageio.read_exr_metadata(tmp_path / "m.exr")
    assert meta["rtsss:spp"] == 10 and json.loads(meta["rtsss:merged"]) == ["0/3", "1/3", "2/3"]


def test_merge_refuses_what_does_not_belong_together(tmp_path):
    f = small(tmp_path)
    other = json.loads(f.read_text())
    other["materials"]["floor"]["color"] = [0.4, 0.4, 0.4]
    g = tmp_path / "t.json"
    g.write_text(json.dumps(other))

    def batch(name, *extra, scene=f, k=0, n=2):
        assert run_cli("render", scene, "--spp", 4, "--batch", f"{k}/{n}", *extra, "-o", tmp_path / name).returncode == 0
        return tmp_path / name

    a, b = batch("a.exr"), batch("b.exr", k=1)
    cases = [([a, batch("c.exr", scene=g, k=1)], "different scenes"),
             ([a, batch("d.exr", "--opt", "max_depth=1", k=1)], "different options"),
             ([a, batch("e.exr", "--seed", 3, k=1)], "different options, spp or seed"),
             ([a, a], "given twice"),
             ([a, batch("f.exr", k=1, n=4)], "split the render differently")]
    assert run_cli("render", f, "--spp", 4, "-o", tmp_path / "plain.exr").returncode == 0
    cases.append(([a, tmp_path / "plain.exr"], "not a batch file"))
    for files, text in cases:
        r = run_cli("merge", *files, "-o", tmp_path / "m.exr")
        assert r.returncode == 2 and text in r.stderr and "Traceback" not in r.stderr, (text, r.stderr)
    with pytest.warns(RuntimeWarning, match="missing 1/2"):
        layers, meta = merge([a])
    assert json.loads(meta["rtsss:batches_missing"]) == ["1/2"] and meta["rtsss:stopped"] == 1
    assert run_cli("merge", a, b, "-o", tmp_path / "ok.exr").returncode == 0
    again = run_cli("merge", a, b, "-o", tmp_path / "ok.exr")
    assert again.returncode == 2 and "--force" in again.stderr
    assert run_cli("merge", a, b, "-o", tmp_path / "ok.png").returncode == 2


def test_adaptive_batches_merge_by_their_sample_counts(tmp_path):
    """Adaptive sampling is per batch: the merge weights each pixel by its batch's sample_count."""
    scene = load_scene(small(tmp_path))
    files = []
    for k in range(2):
        first, count = batch_range(k, 2, 80)
        r = render(scene, spp=count, seed=2, first_pass=first, adaptive_threshold=0.05)
        files.append(tmp_path / f"a{k}.exr")
        imageio.write_exr(files[-1], r.aovs, metadata=batch_metadata(r, k, 2, 80, scene.to_core()))
    layers, _ = merge(files)
    parts = [imageio.read_exr(p) for p in files]
    n = [p["sample_count"].astype(np.float64) for p in parts]
    assert np.array_equal(layers["sample_count"], (n[0] + n[1]).astype(np.float32))
    expect = (parts[0]["color"] * n[0] + parts[1]["color"] * n[1]) / (n[0] + n[1])
    assert np.allclose(layers["color"], expect, rtol=1e-6)


@pytest.mark.parametrize("text", ["3/3", "1", "a/b", "-1/2", "0/0"])
def test_bad_batch_is_one_error(text, tmp_path):
    with pytest.raises(ValueError, match="--batch"):
        parse_batch(text)
    r = run_cli("render", small(tmp_path), "--spp", 4, "--batch", text, "-o", tmp_path / "x.exr")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    r = run_cli("render", small(tmp_path), "--spp", 2, "--batch", "0/3", "-o", tmp_path / "y.exr")
    assert r.returncode == 2 and "at most 2 batches" in r.stderr


def test_merge_names_what_differs_warns_of_short_batches_and_checks_versions(tmp_path):
    """Review findings: a mismatch showed two option hashes, never the field; a batch stopped early (Ctrl-C,
    --time-limit) merged without a word; batches of another rtsss version merged."""
    from rtsss import cli
    scene = load_scene(small(tmp_path))

    def write(name, k, seed=0, stopped=False, software=None):
        first, count = batch_range(k, 2, 8)
        r = render(scene, spp=1 if stopped else count, seed=seed, first_pass=first)
        meta = batch_metadata(r, k, 2, 8, scene.to_core())
        meta.update({"rtsss:stopped": 1} if stopped else {}, **({"software": software} if software else {}))
        imageio.write_exr(tmp_path / name, r.aovs, metadata=meta)
        return tmp_path / name

    a = write("a.exr", 0)
    with pytest.raises(ValueError, match=r"different options, spp or seed \(seed: \S+a\.exr '0', \S+s\.exr '1'\)"):
        merge([a, write("s.exr", 1, seed=1)])
    with pytest.raises(ValueError, match="different rtsss versions"):
        merge([a, write("v.exr", 1, software="rtsss 0.0.1")])
    with pytest.warns(RuntimeWarning, match=r"stopped before their passes were done: \S+short\.exr \(1/2: 1 of 4 "
                                            r"passes\)"):
        merge([a, write("short.exr", 1, stopped=True)])
    out = tmp_path / "new" / "folder" / "m.exr"   # made before the batches are read, as render makes its own
    assert cli.main(["merge", str(a), str(write("b.exr", 1)), "-o", str(out)]) == 0 and out.is_file()


def test_a_merge_of_batches_from_different_devices_names_them_all(tmp_path):
    """Found in review: the merged header kept the first batch's rtsss:device, so a merge of CPU and GPU
    batches claimed to be all CPU. It now names every device (rtsss:devices) and no single one."""
    scene = load_scene(small(tmp_path))
    files = []
    for k, device in enumerate(("cuda (NVIDIA H100)", "cpu", "cpu")):
        first, count = batch_range(k, 3, 6)
        res = render(scene, spp=count, seed=2, first_pass=first)
        meta = {**batch_metadata(res, k, 3, 6, scene.to_core()), "rtsss:device": device}
        imageio.write_exr(tmp_path / f"d{k}.exr", res.aovs, metadata=meta)
        files.append(tmp_path / f"d{k}.exr")
    _, header = merge(files)
    assert header["rtsss:devices"] == "cpu,cuda (NVIDIA H100)" and "rtsss:device" not in header
