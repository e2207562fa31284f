"""Writes examples/model.ply: a bare mesh for `rtsss render examples/model.ply` (README), a pebble about 8 cm
across (in metres, the unit of the skin-like material a bare mesh gets): an icosphere of 5120 triangles, squashed
to two thirds of its height and displaced along its normals by a few smooth bumps. No random numbers: the same
file every time.

    python examples/make_model.py        # then: rtsss render examples/model.ply -o out/model.png
"""

from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).resolve().parent
RADIUS = 0.04          # metres
SQUASH = (1.0, 0.65, 0.85)   # x, y (up), z
BUMPS = 0.12           # relative height of the bumps


def pebble() -> trimesh.Trimesh:
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=1.0)
    v = sphere.vertices
    x, y, z = v[:, 0], v[:, 1], v[:, 2]
    bump = 1.0 + BUMPS * (np.sin(3.0 * x + 1.0) * np.sin(2.0 * z + 0.5) + 0.5 * np.cos(4.0 * y + 2.0 * x))
    positions = v * bump[:, None] * np.array(SQUASH) * RADIUS
    return trimesh.Trimesh(positions, sphere.faces, process=False)


if __name__ == "__main__":
    mesh = pebble()
    assert mesh.is_watertight and mesh.volume > 0   # closed, wound outward: a subsurface object
    (HERE / "model.ply").write_bytes(trimesh.exchange.ply.export_ply(mesh, encoding="binary"))
    print(f"wrote {HERE / 'model.ply'}: {len(mesh.faces)} triangles, {mesh.extents.round(3)} m")
