"""The cost of --checkpoint per chunk (issue 14; docs/farm.md): one plain render of 16 passes of the
default scene against render_checkpointed with 16 one-pass chunks, written after every chunk
(--checkpoint-interval 0) and on the default schedule (writing at most 5 % of the time), twice each.

    python bench/checkpoint_cost.py [--size 256]
"""

import argparse
import shutil
import tempfile
import time

import rtsss
from rtsss.checkpoint import render_checkpointed
from rtsss.default_scene import default_scene


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", type=int, default=256)
    a = ap.parse_args()
    s = default_scene()
    s.width = s.height = a.size
    rtsss.render(s, spp=1)  # (first-call costs out of the times)
    for _ in range(2):
        t = time.perf_counter()
        rtsss.render(s, spp=16, seed=1)
        plain = time.perf_counter() - t
        line = f"plain {plain:.2f} s"
        for interval, name in ((0.0, "written every chunk"), (None, "default schedule")):
            folder = tempfile.mkdtemp()
            t = time.perf_counter()
            render_checkpointed(s, folder, False, every=1, spp=16, seed=1, interval=interval)
            chunked = time.perf_counter() - t
            shutil.rmtree(folder)
            line += f"; {name} {chunked:.2f} s ({(chunked - plain) / 16 * 1e3:.0f} ms per chunk)"
        print(line)

if __name__ == "__main__":
    main()
