"""Checkpoint and resume (rtsss.checkpoint, docs/farm.md; issue 14): a render killed with SIGKILL at random
moments resumes to the image of an uninterrupted render, bit for bit; no temporary file survives, and none is
read as a checkpoint; a checkpoint of another render is refused."""

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from rtsss import imageio

from cli_util import example_scene_file



def scene_file(tmp_path, size=64):
    return example_scene_file(tmp_path, size)


def command(f, out, ck, *extra):
    return [sys.executable, "-m", "rtsss.cli", "render", str(f), "--spp", "60", "--seed", "9", "-o", str(out),
            "--checkpoint", str(ck), *map(str, extra)]


def wait_for_checkpoint(p, state):
    """Poll until the render `p` has written `state` or has ended; the moment it was seen (perf_counter)."""
    while p.poll() is None and not state.exists():
        time.sleep(0.002)
    return time.perf_counter()


def test_sigkill_at_random_moments_then_resume_is_bit_identical(tmp_path, rng):
    """Half the kills fall at a random moment of the whole process (start-up, a write, the end); the other half at a
    random moment of the render after its first checkpoint, the span measured here by one checkpointed render
    (on a 2-core machine the render is a quarter of the process, so kills over the process alone resumed a
    checkpoint in about 5 of 20 trials, and a bound of 5 failed half the time)."""
    f = scene_file(tmp_path)
    plain = tmp_path / "plain.exr"
    t0 = time.perf_counter()
    assert subprocess.run([sys.executable, "-m", "rtsss.cli", "render", str(f), "--spp", "60", "--seed", "9", "-o",
                           str(plain)], capture_output=True).returncode == 0
    run_time = time.perf_counter() - t0
    expect = imageio.read_exr(plain)
    ck = tmp_path / "ck_span"
    p = subprocess.Popen(command(f, tmp_path / "span.exr", ck), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    seen = wait_for_checkpoint(p, ck / "checkpoint.npz")
    p.wait()
    span = time.perf_counter() - seen   # from the first checkpoint to the render's end
    mid_render_trials = killed_mid_render = 0
    for trial in range(20):
        ck, out = tmp_path / f"ck{trial}", tmp_path / f"out{trial}.exr"
        state = ck / "checkpoint.npz"
        every_chunk = ["--checkpoint-interval", "0"] if trial % 2 else []   # both write schedules
        mid_render = trial // 2 % 2 == 1
        p = subprocess.Popen(command(f, out, ck, *every_chunk), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        if mid_render:
            mid_render_trials += 1
            wait_for_checkpoint(p, state)
            time.sleep(float(rng.uniform(0.0, 0.8)) * span)
        else:
            time.sleep(float(rng.uniform(0.1, 1.1)) * run_time)
        p.send_signal(signal.SIGKILL)
        p.wait()
        if state.exists():   # whatever the moment, the checkpoint there is whole
            killed_mid_render += mid_render
            with np.load(state) as z:
                assert 1 <= json.loads(bytes(z["meta"]).decode())["done"] <= 60
        resume = ["--resume"] if state.exists() else []
        r = subprocess.run(command(f, out, ck, *resume), capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        got = imageio.read_exr(out)
        for name in expect:
            assert np.array_equal(got[name], expect[name]), (trial, name)
        leftovers = [x.name for x in (list(ck.iterdir()) if ck.exists() else []) + list(tmp_path.glob(f".out{trial}*"))]
        assert leftovers == [] and not ck.exists(), (trial, leftovers)   # checkpoint and folder removed, no temporaries
    # Each kill timed inside the measured span finds a checkpoint unless that render ran 25 % faster than the
    # measuring one; half of them is a bound that only a render writing no checkpoint (or removing it early) fails.
    assert killed_mid_render >= mid_render_trials // 2, (killed_mid_render, mid_render_trials, span)


def test_ctrl_c_keeps_the_checkpoint_and_resume_finishes(tmp_path):
    f = scene_file(tmp_path, 96)
    ck, out = tmp_path / "ck", tmp_path / "o.exr"
    p = subprocess.Popen(command(f, out, ck), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    for _ in range(400):
        if (ck / "checkpoint.npz").exists():
            break
        time.sleep(0.01)
    p.send_signal(signal.SIGINT)
    err = p.communicate()[1]
    if p.returncode == 0:
        pytest.skip("the render finished before the interrupt")
    assert p.returncode == 130 and "stopped after" in err, err
    assert (ck / "checkpoint.npz").exists() and out.exists()   # what was done is written, and resumable
    assert subprocess.run(command(f, out, ck, "--resume"), capture_output=True).returncode == 0
    full = tmp_path / "full.exr"
    assert subprocess.run([sys.executable, "-m", "rtsss.cli", "render", str(f), "--spp", "60", "--seed", "9", "-o",
                           str(full)], capture_output=True).returncode == 0
    assert np.array_equal(imageio.read_exr(out)["color"], imageio.read_exr(full)["color"])


def test_a_checkpoint_of_another_render_is_refused(tmp_path):
    f = scene_file(tmp_path, 16)
    ck = tmp_path / "ck"
    p = subprocess.Popen(command(f, tmp_path / "a.exr", ck), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(500):
        if (ck / "checkpoint.npz").exists():
            break
        time.sleep(0.005)
    p.send_signal(signal.SIGKILL)
    p.wait()
    if not (ck / "checkpoint.npz").exists():
        pytest.skip("no checkpoint was written before the kill")
    cases = [(["--resume", "--opt", "max_depth=1"], "other options"),
             (["--resume", "--seed", "3"], "other options or seed"),
             ([], "exists"),
             (["--resume", "--checkpoint-every", "2"], "another --checkpoint-every")]
    for extra, text in cases:
        r = subprocess.run(command(f, tmp_path / "b.exr", ck, *extra), capture_output=True, text=True)
        assert r.returncode == 2 and text in r.stderr and "Traceback" not in r.stderr, (extra, r.stderr)
    r = subprocess.run([sys.executable, "-m", "rtsss.cli", "render", str(f), "--resume", "-o", str(tmp_path / "c.exr")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "go with --checkpoint" in r.stderr


def test_a_damaged_checkpoint_is_one_error(tmp_path):
    """Review finding: a truncated checkpoint gave a BadZipFile traceback, one with an odd header a KeyError, and
    one claiming more passes than the render has wrote a wrong image."""
    f = scene_file(tmp_path, 16)
    ck = tmp_path / "ck"
    ck.mkdir()
    meta = {"version": 1}
    cases = {"truncated": b"PK\x03\x04 not a whole zip", "header list": None, "too many passes": None}
    for name, data in cases.items():
        state = ck / "checkpoint.npz"
        if data is not None:
            state.write_bytes(data)
        else:
            header = [1, 2] if name == "header list" else dict(meta, done=100)
            np.savez(state, meta=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8))
        r = subprocess.run(command(f, tmp_path / "o.exr", ck, "--resume"), capture_output=True, text=True)
        assert r.returncode == 2 and "checkpoint" in r.stderr and "Traceback" not in r.stderr, (name, r.stderr)
    (ck / "checkpoint.npz").unlink()
    (tmp_path / "afile").write_text("x")
    r = subprocess.run(command(f, tmp_path / "o.exr", tmp_path / "afile"), capture_output=True, text=True)
    assert r.returncode == 2 and "is a file, not a folder" in r.stderr
    adaptive = json.loads(f.read_text())
    adaptive["integrator"]["adaptive_threshold"] = 0.5   # in the scene, not on the command line
    g = tmp_path / "adaptive.json"
    g.write_text(json.dumps(adaptive))
    r = subprocess.run(command(g, tmp_path / "o.exr", tmp_path / "ck2"), capture_output=True, text=True)
    assert r.returncode == 2 and "adaptive sampling is not checkpointed" in r.stderr, r.stderr


def test_a_checkpoint_named_as_an_output_or_refused_leaves_nothing(tmp_path, capsys):
    """Review findings: --checkpoint naming the output rendered everything, then failed on a temporary's
    name, leaving a folder of the output's name; a refused adaptive render left its checkpoint folder."""
    from rtsss import cli
    f = example_scene_file(tmp_path, 8)
    out = tmp_path / "same.exr"
    for ck in (out, out.with_suffix(".png")):
        assert cli.main(["render", str(f), "--spp", "2", "-o", str(out), "--checkpoint", str(ck)]) == 2
        assert "is an output of the render" in capsys.readouterr().err
        assert not out.exists() and not out.with_suffix(".png").exists()
    ck = tmp_path / "ck"
    assert cli.main(["render", str(f), "--spp", "4", "-o", str(out), "--checkpoint", str(ck), "--adaptive",
                     "0.1"]) == 2
    assert "adaptive sampling is not checkpointed" in capsys.readouterr().err and not ck.exists()


def test_checkpoint_writes_cost_a_bounded_share_of_the_render(tmp_path, monkeypatch):
    """Found in review: a checkpoint was written after every pass whatever it cost (1.7 GB at 4K, 37-48 ms at
    256² against a 56 ms pass). By default the writes after the first now take at most 1/OVERHEAD_RATIO of
    the render's time; --checkpoint-interval 0 writes after every chunk; a stop writes what is done."""
    from rtsss import checkpoint, load_scene
    scene = load_scene(scene_file(tmp_path, 16))
    real, writes = checkpoint._save, []

    def slow_save(path, done, *rest):   # a write as slow as a large image's
        t0 = time.perf_counter()
        time.sleep(0.02)
        real(path, done, *rest)
        writes.append((done, time.perf_counter() - t0))

    monkeypatch.setattr(checkpoint, "_save", slow_save)
    t0 = time.perf_counter()
    res = checkpoint.render_checkpointed(scene, tmp_path / "a", False, spp=40, seed=1)
    wall = time.perf_counter() - t0
    assert res.spp == 40 and writes[0][0] == 1
    assert sum(t for _, t in writes[1:]) <= wall / checkpoint.OVERHEAD_RATIO, (writes, wall)
    writes.clear()
    checkpoint.render_checkpointed(scene, tmp_path / "b", False, spp=12, seed=1, interval=0)
    assert [d for d, _ in writes] == list(range(1, 12))   # every chunk but the last (the outputs hold it)
    writes.clear()
    stop = lambda done, total: done < 5 * 16 * 16   # noqa: E731 - stop once 5 passes' pixel samples are done
    res = checkpoint.render_checkpointed(scene, tmp_path / "c", False, spp=40, seed=1, progress=stop)
    assert res.stopped and writes[-1][0] == res.spp >= 1   # the stop wrote the passes done
    with np.load(tmp_path / "c" / "checkpoint.npz") as z:
        assert json.loads(bytes(z["meta"]).decode())["done"] == res.spp
    with pytest.raises(ValueError, match="--checkpoint-interval -1"):
        checkpoint.render_checkpointed(scene, tmp_path / "d", False, spp=2, interval=-1)
