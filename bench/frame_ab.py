"""No silent GPU slowdowns (issue 13): the frame benchmark of two builds, timed alternately in one run, the
ratio of every frame configuration, and a failure for every slowdown above 3 % that bench/RESULTS.md does
not name.

    python bench/frame_ab.py --base /tmp/rtsss-base --new /tmp/rtsss-site [--rounds 2] [--logs DIR]

--base and --new are the PYTHONPATH folders the two builds are installed in (bench/gpu.sh and
bench/device_ab.sh build them); each round runs `bench/bench_gpu.py --frames-only` once per build,
base first. The table compares the means over the rounds of each configuration's mean frame time.

A slowdown is named in RESULTS.md by a line of its "Known slowdowns" list,

    - `head_full`: +4.8 %, the thin-slab correction's thickness ray (run 12)

whose key is the configuration (scene_config, as the table prints it) and whose text says what costs it.
Exit status 1 when a configuration is slower by more than the tolerance and not named.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TOLERANCE = 0.03
_ROW = re.compile(r"^\| (\w+)_frame_ms \| ([0-9.eE+-]+) \|$")
_KNOWN = re.compile(r"^- `(\w+)`: (.+)$")


def parse_frames(text: str) -> dict[str, float]:
    """{scene_config: mean frame ms} from bench_gpu.py's table rows (`| head_full_frame_ms | 25.4 |`)."""
    out = {}
    for line in text.splitlines():
        m = _ROW.match(line.strip())
        if m:
            out[m.group(1)] = float(m.group(2))
    return out


def known_slowdowns(results_md: str) -> dict[str, str]:
    """{scene_config: reason} from the "Known slowdowns" list of bench/RESULTS.md."""
    known, inside = {}, False
    for line in results_md.splitlines():
        if line.startswith("#"):
            inside = "known slowdowns" in line.lower()
            continue
        m = _KNOWN.match(line.strip()) if inside else None
        if m:
            known[m.group(1)] = m.group(2)
    return known


def compare(base: list[dict], new: list[dict], known: dict[str, str], tolerance: float = TOLERANCE):
    """Rows (config, base ms, new ms, ratio, verdict) over the configurations both builds timed, and whether
    every slowdown above the tolerance is named."""
    rows, ok = [], True
    keys = [k for k in new[0] if all(k in b for b in base + new)]
    for k in keys:
        b = sum(r[k] for r in base) / len(base)
        n = sum(r[k] for r in new) / len(new)
        ratio = n / b
        if ratio <= 1 + tolerance:
            verdict = "ok"
        elif k in known:
            verdict = f"slower, named: {known[k]}"
        else:
            verdict = f"FAIL: {100 * (ratio - 1):+.1f} %, not named in bench/RESULTS.md (Known slowdowns)"
            ok = False
        rows.append((k, b, n, ratio, verdict))
    return rows, ok


def run_frames(path: str, log: Path | None) -> dict[str, float]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([path, os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep))
    # The build must be the one in the path's first folder: a failed baseline build would otherwise fall
    # through to the next folder's rtsss and time the new build against itself.
    first = os.path.realpath(path.split(os.pathsep)[0])
    where = subprocess.run([sys.executable, "-c", "import rtsss; print(rtsss.__file__)"], env=env,
                           capture_output=True, text=True).stdout.strip()
    if not os.path.realpath(where).startswith(first + os.sep):
        raise SystemExit(f"frame_ab: no rtsss build in {first} (python imports {where or 'none'}): its build failed?")
    p = subprocess.run([sys.executable, str(ROOT / "bench" / "bench_gpu.py"), "--frames-only"], env=env,
                       capture_output=True, text=True, timeout=int(os.environ.get("FRAME_TIMEOUT", "150")))
    if log is not None:
        log.write_text(p.stdout + p.stderr)
    frames = parse_frames(p.stdout)
    if p.returncode != 0 or not frames:
        raise SystemExit(f"bench_gpu.py --frames-only with {path} failed ({p.returncode}): {p.stderr[-500:]}")
    return frames


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, help="PYTHONPATH folder of the baseline build")
    ap.add_argument("--new", required=True, help="PYTHONPATH folder of the build under test")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--logs", type=Path, default=None, help="folder for each run's output")
    ap.add_argument("--tolerance", type=float, default=TOLERANCE)
    args = ap.parse_args(argv)
    base, new = [], []
    for i in range(args.rounds):
        base.append(run_frames(args.base, args.logs and args.logs / f"frames_base{i + 1}.log"))
        new.append(run_frames(args.new, args.logs and args.logs / f"frames_new{i + 1}.log"))
    rows, ok = compare(base, new, known_slowdowns((ROOT / "bench" / "RESULTS.md").read_text()), args.tolerance)
    print(f"\n| configuration (mean of {args.rounds} rounds) | base ms | new ms | new / base | |\n|---|---|---|---|---|")
    for k, b, n, r, v in rows:
        print(f"| {k} | {b:.2f} | {n:.2f} | {r:.3f} | {v} |")
    only_new = sorted(set(new[0]) - {k for k, *_ in rows})
    if only_new:
        print(f"(new configurations, no baseline: {', '.join(only_new)})")
    print("frame regression check:", "passed" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
