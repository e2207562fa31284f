"""bench/frame_ab.py, the GPU frame regression check (issue 13): its decisions, on made-up benchmark output
(the GPU run itself is bench/gpu.sh's). Mutation checks: with the tolerance test inverted, or the Known
slowdowns list not read, test_an_unnamed_slowdown_fails / test_a_named_slowdown_passes fail."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

import frame_ab  # noqa: E402

OUT = """[ok] something
| head_full_frame_ms | {a} |
| head_full_frame_min_ms | 1.0 |
| head_realtime_frame_ms | {b} |
| gpu | NVIDIA H100 80GB HBM3 |
"""
RESULTS = """# Results
## Known slowdowns
Text.

- `head_realtime`: +5 %, the thin-slab thickness ray (run 12)

## Other
- `head_full`: not in the list above
"""


def frames(a, b):
    return frame_ab.parse_frames(OUT.format(a=a, b=b))


def test_the_benchmark_rows_are_read():
    assert frames(25.5, 12.25) == {"head_full": 25.5, "head_realtime": 12.25}


def test_the_known_slowdowns_list_is_read_from_its_section_only():
    assert frame_ab.known_slowdowns(RESULTS) == {"head_realtime": "+5 %, the thin-slab thickness ray (run 12)"}


def test_an_unnamed_slowdown_fails():
    rows, ok = frame_ab.compare([frames(25.0, 12.0)] * 2, [frames(26.0, 12.0)] * 2, frame_ab.known_slowdowns(RESULTS))
    assert not ok
    verdict = dict((k, v) for k, *_, v in rows)
    assert verdict["head_full"].startswith("FAIL: +4.0 %") and verdict["head_realtime"] == "ok"


def test_a_named_slowdown_and_noise_within_the_tolerance_pass():
    rows, ok = frame_ab.compare([frames(25.0, 12.0)], [frames(25.5, 12.9)], frame_ab.known_slowdowns(RESULTS))
    assert ok
    verdict = dict((k, v) for k, *_, v in rows)
    assert verdict["head_full"] == "ok" and verdict["head_realtime"].startswith("slower, named")


def test_the_landed_commit_is_recorded():
    ref = (ROOT / "bench" / "LANDED").read_text().split()[0]
    assert len(ref) >= 7 and all(c in "0123456789abcdef" for c in ref)


def test_a_baseline_folder_without_a_build_is_refused(tmp_path):
    import pytest
    with pytest.raises(SystemExit, match="no rtsss build in"):
        frame_ab.run_frames(f"{tmp_path}{__import__('os').pathsep}/nonexistent", None)
