"""rtsss farm (rtsss.farm, docs/farm.md; issue 14): batches as tasks on a local Ray cluster started here, merged
to the bit as a single process merges the same batches, also when a worker dies mid-batch; without Ray, one
clear error."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rtsss import imageio, load_scene, render
from rtsss.batches import batch_range, merge_layers

from cli_util import block_imports, example_scene_file

ROOT = Path(__file__).resolve().parents[1]


def scene(tmp_path, size=32):
    return load_scene(example_scene_file(tmp_path, size))


@pytest.fixture(scope="module")
def local_ray(tmp_path_factory):
    ray = pytest.importorskip("ray")
    import os

    from rtsss.farm import FAULT_ENV
    faults = tmp_path_factory.mktemp("faults")
    os.environ[FAULT_ENV] = str(faults)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             runtime_env={"env_vars": {FAULT_ENV: str(faults)}})
    yield faults
    ray.shutdown()
    os.environ.pop(FAULT_ENV, None)


def single_process(s, spp, n, seed):
    items = []
    for k in range(n):
        first, count = batch_range(k, n, spp)
        r = render(s, spp=count, seed=seed, threads=1, first_pass=first)
        items.append((k, r.aovs, r.spp))
    return merge_layers(items)


def test_farm_merges_as_a_single_process_does(local_ray, tmp_path):
    from rtsss.farm import farm
    s = scene(tmp_path)
    seen = []
    layers, header = farm(s, 20, 5, seed=4, progress=lambda d, t, rate: seen.append((d, t)))
    expect = single_process(s, 20, 5, 4)
    assert set(layers) == set(expect)
    for name in expect:
        assert np.array_equal(layers[name], expect[name]), name
    assert header["rtsss:spp"] == 20 and seen[-1] == (5, 5)


def test_a_worker_that_dies_mid_batch_changes_nothing(local_ray, tmp_path):
    from rtsss.farm import farm
    s = scene(tmp_path)
    (local_ray / "kill-2").write_text("")   # batch 2's first attempt kills its worker halfway
    layers, _ = farm(s, 12, 4, seed=1)
    assert not (local_ray / "kill-2").exists()   # the fault happened, and Ray ran the batch again
    expect = single_process(s, 12, 4, 1)
    for name in expect:
        assert np.array_equal(layers[name], expect[name]), name


def test_without_ray_one_clear_error(monkeypatch, tmp_path):
    block_imports(monkeypatch, "ray")
    from rtsss.farm import farm
    with pytest.raises(ImportError, match=r"pip install 'rtsss\[cluster\]'"):
        farm(scene(tmp_path, 8), 4, 2)
    monkeypatch.undo()
    code = ("import builtins, sys\nreal = builtins.__import__\n"
            "def f(n, *a, **k):\n    if n == 'ray': raise ImportError('no ray')\n    return real(n, *a, **k)\n"
            "builtins.__import__ = f\nfrom rtsss.cli import main\n"
            f"sys.exit(main(['farm', {str(ROOT / 'examples' / 'scene.json')!r}, '--batches', '2', '-o', "
            f"{str(tmp_path / 'f.exr')!r}]))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 2 and "rtsss[cluster]" in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_frames_and_sweeps_are_jobs_of_their_own_batches(local_ray, tmp_path):
    """An animated camera (a list of cameras) and a sweep (a list of option sets): every job scheduled at
    once, each merged to the bit as a single process merges its batches."""
    import copy

    from rtsss.farm import farm_jobs, job_cameras, job_sweep
    s = scene(tmp_path, 16)
    cams = [{"position": [0.0, 0.3, 1.2], "look_at": [0, 0.1, 0], "fov": 30},
            {"position": [0.4, 0.3, 1.1], "look_at": [0, 0.1, 0], "fov": 35}]
    frames = farm_jobs(s, 6, 2, job_cameras(s, cams), seed=3)
    for cam, (layers, header) in zip(cams, frames):
        frame = copy.copy(s)
        frame.set_camera(cam["position"], cam["look_at"], fov=cam["fov"])
        expect = single_process(frame, 6, 2, 3)
        assert np.array_equal(layers["color"], expect["color"])
    assert frames[0][1]["rtsss:scene_hash"] != frames[1][1]["rtsss:scene_hash"]
    sweep = [{"max_depth": 1}, {"specular": False}]
    runs = farm_jobs(s, 4, 2, job_sweep(sweep), seed=3)
    for opts, (layers, _) in zip(sweep, runs):
        items = []
        for k in range(2):
            first, count = batch_range(k, 2, 4)
            r = render(s, spp=count, seed=3, threads=1, first_pass=first, **opts)
            items.append((k, r.aovs, r.spp))
        assert np.array_equal(layers["color"], merge_layers(items)["color"])
    with pytest.raises(ValueError, match=r"cameras\[1\]"):
        job_cameras(s, [cams[0], {"position": [0, 0, 0], "look_at": [0, 0, 0]}])
    with pytest.raises(ValueError, match=r"sweep\[0\]: max_depth"):
        farm_jobs(s, 4, 2, job_sweep([{"max_depth": -1}]))
    f = tmp_path / "cams.json"
    f.write_text(json.dumps(cams))
    r = subprocess.run([sys.executable, "-m", "rtsss.cli", "farm", str(tmp_path / "s.json"), "--spp", "2",
                        "--batches", "2", "--workers", "2", "--cameras", str(f), "-o", str(tmp_path / "anim.exr")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "anim.frame0000.exr").exists() and (tmp_path / "anim.frame0001.exr").exists()


def test_workers_need_no_shared_filesystem(local_ray, tmp_path):
    """The scene travels through Ray's object store: its mesh and texture files may be gone once it is
    loaded."""
    import shutil

    from rtsss.farm import farm
    trimesh = pytest.importorskip("trimesh")
    Image = pytest.importorskip("PIL.Image")
    folder = tmp_path / "assets"
    folder.mkdir()
    trimesh.creation.icosphere(subdivisions=2, radius=0.1).export(folder / "ball.ply")
    Image.fromarray((np.random.default_rng(0).random((4, 4, 3)) * 255).astype(np.uint8)).save(folder / "t.png")
    d = json.loads((ROOT / "examples" / "scene.json").read_text())
    d["film"].update(width=16, height=16)
    d["materials"]["floor"] = {"type": "diffuse", "color": {"texture": "assets/t.png"}}
    d["shapes"][0] = {"type": "mesh", "file": "assets/ball.ply", "material": "skin"}
    (tmp_path / "m.json").write_text(json.dumps(d))
    s = load_scene(tmp_path / "m.json")
    expect = single_process(s, 4, 2, 0)
    shutil.rmtree(folder)
    layers, _ = farm(s, 4, 2)
    assert np.array_equal(layers["color"], expect["color"])


def test_tasks_no_node_can_run_are_refused_not_waited_for(local_ray, tmp_path):
    """Review finding: --device cuda without a GPU, or more threads per task than a node has, hung for ever."""
    from rtsss.farm import farm, farm_jobs, job_sweep
    s = scene(tmp_path, 8)
    with pytest.raises(ValueError, match="no node of the Ray cluster has a GPU"):
        farm(s, 2, 2, device="cuda")
    with pytest.raises(ValueError, match="--threads-per-task 64"):
        farm(s, 2, 2, threads_per_task=64)
    with pytest.raises(ValueError, match="no node of the Ray cluster has a GPU"):
        farm_jobs(s, 2, 2, job_sweep([{"device": "cuda"}]))
    with pytest.raises(ValueError, match="--batches 4"):
        farm(s, 2, 4)


def test_farm_overwrites_nothing(tmp_path):
    (tmp_path / "keep.png").write_text("mine")
    r = subprocess.run([sys.executable, "-m", "rtsss.cli", "farm", str(ROOT / "examples" / "scene.json"), "--spp",
                        "2", "--batches", "2", "-o", str(tmp_path / "keep.exr")], capture_output=True, text=True)
    assert r.returncode == 2 and "keep.png: exists" in r.stderr and (tmp_path / "keep.png").read_text() == "mine"


def test_a_batch_lost_past_its_retries_is_one_error(local_ray, tmp_path):
    """Review finding: a worker killed more often than --retries allowed gave a raw WorkerCrashedError
    traceback (only the worker's own errors, RayTaskError, were caught)."""
    from rtsss.farm import farm
    (local_ray / "kill-1").write_text("")
    with pytest.raises(ValueError, match=r"farm: batch 1 was lost with its worker 1 time\(s\) \(--retries 0\)"):
        farm(scene(tmp_path, 8), 2, 2, retries=0)


def test_sweep_entries_may_not_set_what_the_farm_sets():
    """Review finding: a sweep's first_pass was silently ignored, and its threads ran more threads per task
    than Ray reserved."""
    from rtsss.farm import job_sweep
    for key in ("first_pass", "spp", "threads"):
        with pytest.raises(ValueError, match=rf"sweep\[1\]\.{key}: set by the farm"):
            job_sweep([{}, {key: 2}])
    assert job_sweep([{"device": "cpu"}, {"max_depth": 1}])   # per-entry options stay allowed


def test_an_address_that_does_not_answer_is_refused_at_once(tmp_path):
    """Review finding: --address HOST:PORT with no cluster there hung (ray.init waits for it), and --workers
    with --address was ignored."""
    pytest.importorskip("ray")
    import socket
    with socket.socket() as free:   # a port nobody listens on
        free.bind(("127.0.0.1", 0))
        port = free.getsockname()[1]
    f = example_scene_file(tmp_path, 8)
    base = [sys.executable, "-m", "rtsss.cli", "farm", str(f), "--spp", "2", "--batches", "1", "-o",
            str(tmp_path / "a.exr")]
    r = subprocess.run(base + ["--address", f"127.0.0.1:{port}"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and f"--address 127.0.0.1:{port}: no Ray cluster answers there" in r.stderr, r.stderr
    r = subprocess.run(base + ["--address", "auto", "--workers", "2"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "--workers 2: sizes the local Ray instance" in r.stderr, r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "a.exr").exists()


def test_ctrl_c_keeps_the_batches_done(tmp_path):
    """Review finding: Ctrl-C on `rtsss farm` threw every finished batch away. Now the tasks left are
    cancelled and the image holds the batches done, the header naming the missing ones; exit status 130."""
    pytest.importorskip("ray")
    import os
    import signal
    f = example_scene_file(tmp_path, 32)
    out = tmp_path / "a.exr"
    p = subprocess.Popen([sys.executable, "-m", "rtsss.cli", "farm", str(f), "--spp", "4000", "--batches", "40",
                          "--workers", "1", "-o", str(out)], stderr=subprocess.PIPE, text=True,
                         env={**os.environ, "PYTHONUNBUFFERED": "1"})
    lines = []
    for line in p.stderr:   # the first batch done, then Ctrl-C
        lines.append(line)
        if "rtsss farm: 1/40 batches" in line:
            p.send_signal(signal.SIGINT)
            break
    rest = p.communicate(timeout=120)[1]
    assert p.returncode == 130, "".join(lines) + rest
    meta = imageio.read_exr_metadata(out)
    missing = json.loads(meta["rtsss:batches_missing"])
    assert meta["rtsss:stopped"] == 1 and 0 < len(missing) < 40
    assert meta["rtsss:spp"] == sum(batch_range(k, 40, 4000)[1] for k in range(40) if f"{k}/40" not in missing)
    assert np.all(np.isfinite(imageio.read_exr(out)["color"]))
