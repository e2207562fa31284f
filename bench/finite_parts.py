#!/usr/bin/env python3
"""Small parts of the head's skin against the walk, by band across the image (docs/validation.md §3 "8."): the
method's error where a part is smaller than red's diffusion length (68 mm), each part alone under one directional
light, the camera along -z, max_depth 0 by default.

    .venv/bin/python bench/finite_parts.py block|ridge|plate|ball|step [--light-deg A] [--light-plane yz]
        [--view-deg V] [--batches 32] [--spp 64] [--pixels 40] [--max-depth 0] [--radius 50] [--seed S]
        [--options JSON] [--material skin|jade] [--interface diffuse] [--edge-lean D] [--bands edge]

  block  100 x 80 x 60 mm, its top facing the camera (the method's flat bias, and the block's finite size in red)
  ridge  the same block with a ridge 24 mm wide and 20 mm high along its top (a nose seen from the front)
  plate  a plate 6 x 30 x 50 mm seen face on (an ear)
  ball   a sphere of --radius mm (icosphere, 5 subdivisions)
  step   a floor beside a wall 40 mm high (a concave right-angled corner along x = 0; the wall faces +x, so
         --light-deg 90 lights it alone, and --bands edge bands the floor by its distance from the corner)

--edge-lean D moves the bottom of the block's +x side face D mm out (D < 0: in, the top's edge acute, the side
face's normal then facing away from the top's, n_q . n < 0, so that the method counts its probe hits as the far
side's; D > 0: obtuse, near side's, as at D = 0). The bands are in the image plane, mm across the view at the
origin's distance: with --view-deg V the top's x is foreshortened by cos V and the +x side face comes into view
(at V = 70 the top spans about [-17, 19) mm and the side face the rest).

The light runs along (-0.25, -0.1, -1) unless --light-deg A tilts it A degrees from the z axis towards -x (it comes
from the +x side; A = 0 lights the block's top only, A = 90 its +x side face only); with --light-plane yz it tilts
towards -y instead (it comes from the +y side, and the +x side face stays dark at every A: the top alone lit, seen
without the retro-reflected highlight a light from the camera puts on it). --view-deg V moves the camera V degrees
from the z axis to the +x side, looking at the origin (the top's centre): with A = V the light comes from the camera
(a grazing retro-reflection where both are large).
Prints the walk's mean per band and rtsss's error with its standard error from both sets of batch means.
--bands edge (camera along the axis) bands the block's top by its distance from the +x edge instead, 0-2, 2-5, 5-10,
10-15, 15-20, 20-30, 30-50 and 50-100 mm, and the step's floor by its distance from the corner, 0-2 to 30-50 mm
(validation.md §3, "10.": the light across a convex edge and a concave corner); with --light-plane yz only the
half away from the lit +y side (y < -10 mm, 50 mm or more from it).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import asset_scenes  # noqa: E402
import method_vs_walk as mvw  # noqa: E402
from method_vs_walk import CoreScene, render  # noqa: E402

MM = 1e-3


def prism(poly, y0, y1, centre):
    """A closed prism, outward wound: the (x, z) polygon (mm, star-shaped about `centre`) extruded from y0 to y1."""
    n = len(poly)
    v = [(x, y0, z) for x, z in poly] + [(x, y1, z) for x, z in poly] + [(centre[0], y0, centre[1]),
                                                                          (centre[0], y1, centre[1])]
    v = np.array(v, np.float64) * MM
    faces = []
    for i in range(n):
        j = (i + 1) % n
        faces += [(i, j, n + j), (i, n + j, n + i), (2 * n, j, i), (2 * n + 1, n + i, n + j)]
    out = []
    for a, b, d in faces:  # wind each face away from the prism's axis (sides) or its middle (caps)
        cen = (v[a] + v[b] + v[d]) / 3
        cap = abs(cen[1] - y0 * MM) < 1e-9 or abs(cen[1] - y1 * MM) < 1e-9
        inside = (np.array([cen[0], 0.5 * (y0 + y1) * MM, cen[2]]) if cap
                  else np.array([centre[0] * MM, cen[1], centre[1] * MM]))
        out.append((a, b, d) if np.dot(np.cross(v[b] - v[a], v[d] - v[a]), cen - inside) > 0 else (a, d, b))
    return v.astype(np.float32), np.array(out, np.int32)


def part_scene(kind, pixels, light_deg=None, radius_mm=50.0, material="skin", view_deg=0.0, edge_lean=0.0,
               light_plane="xz"):
    if kind == "ball":
        import trimesh
        s = trimesh.creation.icosphere(5, radius=radius_mm * MM)
        pos, idx, half = s.vertices.astype(np.float32), s.faces.astype(np.int32), 1.02 * radius_mm
    elif kind == "plate":
        (pos, idx), half = prism([(-25, -3), (25, -3), (25, 3), (-25, 3)], -15, 15, (0, 0)), 30.0
    elif kind == "step":  # a floor at z = 0 for x in [0, 150] beside a wall at x = 0 rising 40 mm (x < 0)
        (pos, idx), half = prism([(-50, -60), (150, -60), (150, 0), (0, 0), (0, 40), (-50, 40)], -40, 40,
                                 (-10, -30)), 50.0
    else:
        top = [(12, 0), (0, 20), (-12, 0)] if kind == "ridge" else []
        (pos, idx), half = prism([(-50, -60), (50 + edge_lean, -60), (50, 0)] + top + [(-50, 0)], -40, 40,
                                 (0, -30)), 50.0
    sk = {"skin": asset_scenes.SKIN, "jade": asset_scenes.JADE}[material]
    mat = {"type": "subsurface", "transmission_color": sk["transmission_color"],
           "scattering_color": sk["scattering_color"], "scale": sk["scale"], "anisotropy": sk["anisotropy"],
           "roughness": sk["roughness"], "ior": sk["ior"]}
    if light_deg is None:
        d = np.array([-0.25, -0.1, -1.0])
    else:
        a = math.radians(light_deg)
        d = (np.array([-math.sin(a), 0.0, -math.cos(a)]) if light_plane == "xz" else
             np.array([0.0, -math.sin(a), -math.cos(a)]))
    dist = 0.6
    fov = 2 * math.degrees(math.atan(half * MM / dist))
    mesh = {"positions": pos, "indices": idx, "normals": None, "uvs": None, "material": 0, "object": 0,
            "emission": [0.0, 0.0, 0.0]}
    v = math.radians(view_deg)
    cam = [dist * math.sin(v), 0.0, dist * math.cos(v)]
    return ({"camera": {"position": cam, "look_at": [0, 0, 0], "up": [0, 1, 0], "fov": fov,
                        "width": pixels, "height": pixels},
             "materials": [mat], "meshes": [mesh],
             "lights": [{"type": "directional", "direction": (d / np.linalg.norm(d)).tolist(),
                         "irradiance": [1.0, 1.0, 1.0]}]}, half)


def band_edges(kind, half, bands="image"):
    if bands == "edge" and kind == "step":  # the floor's x, its distance from the corner at x = 0
        return [0, 2, 5, 10, 15, 20, 30, 50]
    if bands == "edge":  # the top's x, by its distance from the +x edge at x = 50 mm
        return [-50, 0, 20, 30, 35, 40, 45, 48, 50]
    if kind == "plate":
        return [-26, -22, -15, -5, 5, 15, 22, 26]
    if kind == "ball":
        return list(np.round(np.linspace(-half, half, 7), 1))
    return [-50, -30, -12, -4, 4, 12, 30, 50]


def band_means(core, integrator, batches, spp, seed, depth, bands, opts):
    out = []
    for i in range(batches):
        r = render(CoreScene(core), spp=spp, integrator=integrator, seed=seed + i, max_depth=depth, **opts)
        out.append([r.color[b].mean(axis=0) for b in bands])
    return np.array(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("part", choices=("block", "ridge", "plate", "ball", "step"))
    ap.add_argument("--light-deg", type=float, default=None, help="the light's angle from the z axis (from +x)")
    ap.add_argument("--view-deg", type=float, default=0.0, help="the camera's angle from the z axis")
    ap.add_argument("--batches", type=int, default=32)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--pixels", type=int, default=40)
    ap.add_argument("--max-depth", type=int, default=0)
    ap.add_argument("--radius", type=float, default=50.0, help="the ball's radius, mm")
    ap.add_argument("--seed", type=int, default=int(time.time()) % 100000)
    ap.add_argument("--options", default="{}", help="JSON: extra rtsss options")
    ap.add_argument("--material", default="skin", choices=("skin", "jade"),
                    help="the head's skin or the dragon's jade (bench/asset_scenes.py)")
    ap.add_argument("--edge-lean", type=float, default=0.0, help="block/ridge: the +x side face's bottom moved, mm")
    ap.add_argument("--light-plane", choices=("xz", "yz"), default="xz",
                    help="the plane --light-deg tilts the light in: xz (from +x) or yz (from +y)")
    ap.add_argument("--bands", choices=("image", "edge"), default="image",
                    help="edge: the block's top by its distance from the +x edge, the step's floor from the corner")
    ap.add_argument("--interface", choices=("dielectric", "diffuse"), default="dielectric",
                    help="diffuse: both renderers behind the diffuse boundary (no internal reflection) instead of "
                         "rtsss's dielectric and the walk's rough_dielectric")
    a = ap.parse_args(argv)
    if a.batches < 2:
        ap.error(f"--batches {a.batches}: expected at least 2 (the standard error needs two batch means)")
    if a.light_deg is not None and not 0.0 <= a.light_deg <= 90.0:
        ap.error(f"--light-deg {a.light_deg}: expected an angle in [0, 90] degrees")
    if a.bands == "edge" and (a.part not in ("block", "step") or a.view_deg or a.edge_lean):
        ap.error(f"--bands edge: the block's top or the step's floor seen along the axis only (part {a.part}, "
                 f"--view-deg {a.view_deg:g}, --edge-lean {a.edge_lean:g})")
    if not 0.0 <= a.view_deg < 90.0:
        ap.error(f"--view-deg {a.view_deg}: expected an angle in [0, 90) degrees")
    if not a.radius > 0:
        ap.error(f"--radius {a.radius}: expected a positive radius in mm")
    extra = mvw.json_options(ap, "--options", a.options)
    if a.edge_lean and a.part not in ("block", "ridge"):
        ap.error(f"--edge-lean {a.edge_lean}: only the block and the ridge have the side face it moves")
    if not -20.0 < a.edge_lean < 20.0:
        ap.error(f"--edge-lean {a.edge_lean}: expected a shift in (-20, 20) mm")
    if a.interface == "diffuse" and "interface" in extra:
        ap.error(f"--interface diffuse and --options {a.options!r}: give the interface once")
    if a.light_plane == "yz" and a.light_deg is None:
        ap.error("--light-plane yz: give the angle too (--light-deg)")
    core, half = part_scene(a.part, a.pixels, a.light_deg, a.radius, a.material, a.view_deg, a.edge_lean,
                            a.light_plane)
    first = render(CoreScene(core), spp=1, integrator="rtsss", seed=1, max_depth=0)
    mask = mvw.mask_of(first)
    x = ((np.arange(a.pixels) + 0.5) / a.pixels * 2 - 1) * half  # mm across the view
    X = np.broadcast_to(x[None, :], mask.shape)
    if a.bands == "edge" and a.light_plane == "yz":
        y = -x  # mm up the view: the image's rows run from +y down
        mask = mask & np.broadcast_to(y[:, None] < -10.0, mask.shape)
    edges = band_edges(a.part, half, a.bands)
    bands, names = [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        b = mask & (X >= lo) & (X < hi)
        if b.any():
            bands.append(b)
            names.append(f"{lo:g}-{hi:g} mm from the corner" if a.bands == "edge" and a.part == "step" else
                         f"{50 - hi:g}-{50 - lo:g} mm from the edge" if a.bands == "edge" else
                         f"x in [{lo:g}, {hi:g}) mm" + (" (image plane)" if a.view_deg else ""))
    if a.bands == "edge" and a.part == "block":
        bands, names = bands[::-1], names[::-1]
    walk_opts, method_opts = dict(mvw.WALK), dict(mvw.METHODS["rtsss"], **extra)
    if a.interface == "diffuse":
        walk_opts["interface"] = method_opts["interface"] = "diffuse"
    w = band_means(core, "randomwalk", a.batches, a.spp, a.seed, a.max_depth, bands, walk_opts)
    m = band_means(core, "rtsss", a.batches, a.spp, a.seed + 10000, a.max_depth, bands, method_opts)
    wm, mm = w.mean(axis=0), m.mean(axis=0)
    se = (mm / wm) * np.sqrt((w.std(axis=0, ddof=1) / wm) ** 2 / a.batches +
                             (m.std(axis=0, ddof=1) / mm) ** 2 / a.batches)
    light = ("along (-0.25, -0.1, -1)" if a.light_deg is None else
             f"{a.light_deg:g} degrees off the axis (from {'+x' if a.light_plane == 'xz' else '+y'})")
    print(f"{a.part}, light {light}, camera {a.view_deg:g} degrees off the axis, edge lean {a.edge_lean:g} mm, interface {a.interface}, max_depth {a.max_depth}, seed {a.seed}, {a.batches} batches of {a.spp} spp, "
          f"rtsss options {extra}")
    print("| band | walk, R / G / B | rtsss error, % | its standard error, % |\n|---|---|---|---|")
    for j, name in enumerate(names):
        print(f"| {name} | " + " / ".join(f"{v:.4f}" for v in wm[j]) + " | " +
              " / ".join(f"{100 * v:+.1f}" for v in mm[j] / wm[j] - 1) + " | " +
              " / ".join(f"{100 * v:.1f}" for v in se[j]) + " |")


if __name__ == "__main__":
    main()
