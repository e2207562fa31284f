"""CPU time of the three integrators on the default scene (192 x 192, 16 spp,
one thread, best of 3), for A/B comparisons of builds on the 2-core machine:

    PYTHONPATH=/tmp/site-of-other-build .venv/bin/python bench/cpu_ab.py
    .venv/bin/python bench/cpu_ab.py

Process CPU time with one thread is less disturbed by other load than wall
time; run the two builds alternately several times (bench/RESULTS.md)."""

import time

import rtsss
from rtsss.default_scene import default_scene

s = default_scene()
s.width = s.height = 192
out = []
for integ in ("path", "rtsss", "randomwalk"):
    ts = []
    for _ in range(3):
        t0 = time.process_time()
        rtsss.render(s, spp=16, integrator=integ, seed=1, threads=1)
        ts.append(time.process_time() - t0)
    out.append(f"{integ}={min(ts):.3f}")
print(" ".join(out))
