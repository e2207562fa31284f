"""``rtsss.default_scene``: the scene ``rtsss render`` draws when given none.

A backlit, ear-like skin shell next to a thick skin sphere on a grey ground:
transmission through the thin part of the shell (about 1 mm) glows red-orange
against a thick base (about 6 mm) and the thick sphere, which only glows at
its edges. Everything is generated here (no external assets); units are
metres, +Y is up, and the camera looks down -Z.

Geometry
    ``ear_shell`` builds the shell: a closed, watertight, outward-wound
    triangle mesh. Its mid-surface is an egg-shaped oval (``EAR_HEIGHT`` by
    ``EAR_WIDTH``) bent into a shallow cup, whose rim curls forward over the
    top and back like the helix of an ear. The mid-surface is offset by
    ``+-shell_thickness / 2`` along its normal, and a half-round strip closes
    the rim. The thickness is 6 mm along the bottom edge and falls smoothly
    with height to 1 mm over the upper 40 % of the shell. The default mesh
    (``resolution`` 96) has 5,282 vertices and 10,560 triangles; the shell is
    about 6.3 cm tall and 3.4 cm wide.

Material (the same for the shell and the sphere)
    ``SKIN``: transmission_color (0.85, 0.55, 0.45), scattering_color
    (1.0, 0.35, 0.2) with scale 0.004, i.e. mean free paths of 4.0, 1.4 and
    0.8 mm in red, green and blue; roughness 0.45, ior 1.4, anisotropy 0.

Lights
    The backlight: a small sphere light (radius 8 mm, radiance 40, i.e.
    about 1.3 W/m^2 on the shell) 8 cm behind the thin upper part of the
    shell, on the camera's line of sight through it, so that the shell hides
    it. A weak directional key light from the front left (irradiance 1.0) and
    a dim constant environment (radiance 0.03). With the default ACES tone
    mapping the thin part comes out orange, the thick base red.

Camera and film
    From 32 cm in front, slightly above, 21 degree vertical field of view,
    framing the shell (left) and a 2.5 cm radius sphere (right); 512 x 512
    pixels, 16 samples per pixel, the "rtsss" integrator.
"""

from __future__ import annotations

from copy import deepcopy
from dataclasses import dataclass

import numpy as np

__all__ = ["default_scene_dict", "default_scene", "ear_shell", "ear_shell_mesh", "shell_thickness", "ShellMesh",
           "SKIN", "EAR_HEIGHT", "EAR_WIDTH", "THICKNESS_MIN", "THICKNESS_MAX"]

# Shell shape, metres. The mid-surface oval has these semi-axes before the rim curls.
EAR_HEIGHT = 0.064
EAR_WIDTH = 0.035
EGG = 0.25              # the oval is this much wider at the top than at the bottom
CUP_DEPTH = 0.008       # the rim of the mid-surface stands this far forward of its centre
CURL_START = 0.72       # the rim curls from this fraction of the radius outward ...
CURL_ANGLE = 2.2        # ... by up to this angle (radians) at the rim, over the top and back
THICKNESS_MIN = 0.001
THICKNESS_MAX = 0.006

SKIN = {
    "type": "subsurface",
    "transmission_color": [0.85, 0.55, 0.45],
    "scattering_color": [1.0, 0.35, 0.2],   # mean free path per channel before scale: 4.0 / 1.4 / 0.8 mm
    "scale": 0.004,
    "anisotropy": 0.0,
    "roughness": 0.45,
    "ior": 1.4,
}
GROUND = {"type": "diffuse", "color": [0.45, 0.45, 0.45]}
GROUND_SIZE = 2.0       # the ground is a square plane at y = 0, +Y up

# Placement, metres, world space.
EAR_YAW_DEGREES = 20.0            # turns the shell's cup a little to the camera's left
GROUND_GAP = 0.0005               # the shell's lowest point floats this far above the ground
SPHERE_CENTER = (0.056, 0.0255, -0.012)
SPHERE_RADIUS = 0.025
CAMERA = {"position": [0.032, 0.055, 0.32], "look_at": [0.032, 0.029, 0.0], "up": [0.0, 1.0, 0.0], "fov": 21.0}
BACKLIGHT_TARGET_HEIGHT = 0.72    # aim through the shell at this fraction of its height (the thin part)
BACKLIGHT_DISTANCE = 0.08         # behind the shell, along the camera's line of sight
BACKLIGHT_RADIUS = 0.008
BACKLIGHT_RADIANCE = [40.0, 40.0, 40.0]
KEY_LIGHT = {"type": "directional", "direction": [0.45, -0.55, -0.70], "irradiance": [1.0, 1.0, 1.0]}
ENVIRONMENT = {"type": "constant", "radiance": [0.03, 0.03, 0.03]}


def _smoothstep(e0, e1, x):
    s = np.clip((np.asarray(x, dtype=np.float64) - e0) / (e1 - e0), 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


# --------------------------------------------------------------------------------------------------------------------
# The shell's mid-surface, on the polar domain rho in [0, 1], theta in [0, 2 pi)
# (theta = 0: the back edge, +X; pi / 2: the top). Local frame: +Z is the front, the cup's open side.


def _oval_radius(theta):
    """The oval's radius vector (x, y) at rho = 1, before the curl: (..., 2) array."""
    x = 0.5 * EAR_WIDTH * np.cos(theta) * (1.0 + EGG * np.sin(theta))
    y = 0.5 * EAR_HEIGHT * np.sin(theta)
    return np.stack([x, y], axis=-1)


def _curl_weight(theta):
    """How much the rim curls at theta: fully over the top and the back, not at the front and the lobe."""
    return _smoothstep(-0.5, 0.5, 0.85 * np.sin(theta) + 0.5 * np.cos(theta))


def _mid_surface(rho, theta):
    """Mid-surface points (..., 3). Beyond CURL_START the surface bends forward
    along a circular arc (constant curvature per theta, no stretching) whose
    angle reaches CURL_ANGLE * _curl_weight at the rim."""
    rho, theta = np.broadcast_arrays(np.asarray(rho, dtype=np.float64), np.asarray(theta, dtype=np.float64))
    r = _oval_radius(theta)
    length = np.linalg.norm(r, axis=-1)
    beyond = np.maximum(rho - CURL_START, 0.0) * length                    # arc length into the curl
    curvature = CURL_ANGLE * _curl_weight(theta) / ((1.0 - CURL_START) * length)
    angle = curvature * beyond
    along = beyond * np.sinc(angle / np.pi)                                 # sin(angle) / curvature
    forward = 0.5 * curvature * beyond ** 2 * np.sinc(angle / (2 * np.pi)) ** 2  # (1 - cos(angle)) / curvature
    radial = np.minimum(rho, CURL_START) + along / length
    z = CUP_DEPTH * rho ** 2 + forward
    return np.concatenate([radial[..., None] * r, z[..., None]], axis=-1)


def _normalize(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _mid_frame(rho, theta, h=1e-5):
    """Unit normal n (the front side) and the unit in-surface outward direction
    m (perpendicular to n, along increasing rho) at mid-surface points."""
    d_rho = _mid_surface(rho + h, theta) - _mid_surface(rho - h, theta)
    d_theta = _mid_surface(rho, theta + h) - _mid_surface(rho, theta - h)
    n = _normalize(np.cross(d_rho, d_theta))
    m = _normalize(d_rho - np.sum(d_rho * n, axis=-1, keepdims=True) * n)
    return n, m


def shell_thickness(rho, theta):
    """The shell's designed thickness (metres) at mid-surface point (rho, theta):
    a smoothstep in the height h = (1 + rho sin(theta)) / 2 (0 at the bottom
    edge, 1 at the top), THICKNESS_MAX for h <= 0.05, THICKNESS_MIN for h >= 0.6."""
    height = 0.5 * (1.0 + np.asarray(rho) * np.sin(theta))                  # 0 at the bottom, 1 at the top
    return THICKNESS_MAX + (THICKNESS_MIN - THICKNESS_MAX) * _smoothstep(0.05, 0.6, height)


# --------------------------------------------------------------------------------------------------------------------
# The closed shell mesh


@dataclass(frozen=True)
class ShellMesh:
    """The ear shell. ``front`` marks the vertices of the front (+n) face,
    not those of the rim strip, and ``thickness`` is ``shell_thickness`` at
    each vertex's mid-surface point (for checking the geometry)."""
    positions: np.ndarray   # float32 (N, 3)
    indices: np.ndarray     # int32 (M, 3), outward winding
    normals: np.ndarray     # float32 (N, 3), smooth, unit
    front: np.ndarray       # bool (N,)
    thickness: np.ndarray   # float64 (N,), metres


def _shell_rows(resolution):
    """The vertex rings of the closed surface, from the front pole over the rim
    to the back pole, as (rho, alpha, on the front face): alpha = pi/2 on the
    front face, -pi/2 on the back face and in between on the half-round rim
    strip. The rings are denser towards the rim, where the surface curls."""
    rings, strip = max(resolution // 4, 3), max(resolution // 12, 3)
    u = np.arange(1, rings + 1) / rings
    rho = u * (1.5 - 0.5 * u)
    alpha = np.pi / 2 - np.pi * np.arange(1, strip) / strip
    return ([(r, np.pi / 2, True) for r in rho] + [(1.0, a, False) for a in alpha]
            + [(r, -np.pi / 2, False) for r in rho[::-1]])


def _ring_points(rho, alpha, theta):
    """Surface points of one ring, mid-surface + t/2 (sin(alpha) n + cos(alpha) m),
    and their thickness t."""
    n, m = _mid_frame(np.full_like(theta, rho), theta)
    t = shell_thickness(rho, theta)
    return _mid_surface(rho, theta) + 0.5 * t[:, None] * (np.sin(alpha) * n + np.cos(alpha) * m), t


def _grid_triangles(n_rings, segments):
    """Triangles of a closed sphere-like grid: vertex 0 is the first pole, then
    n_rings rings of ``segments`` vertices, then the last pole. Outward when
    the rings advance along a direction d with d x (increasing theta) outward."""
    k = np.arange(segments)
    k1 = (k + 1) % segments
    first = 1 + segments * np.arange(n_rings)       # the first vertex of each ring
    last_pole = 1 + segments * n_rings
    tris = [np.stack([np.zeros_like(k), first[0] + k, first[0] + k1], axis=1)]
    for i in range(n_rings - 1):
        a, b = first[i] + k, first[i] + k1
        c, d = first[i + 1] + k1, first[i + 1] + k
        tris += [np.stack([a, d, c], axis=1), np.stack([a, c, b], axis=1)]
    tris.append(np.stack([np.full_like(k, last_pole), first[-1] + k1, first[-1] + k], axis=1))
    return np.concatenate(tris).astype(np.int32)


def vertex_normals(positions, indices):
    """Smooth per-vertex normals: the area-weighted mean of the adjacent face normals."""
    p = positions.astype(np.float64)
    face = np.cross(p[indices[:, 1]] - p[indices[:, 0]], p[indices[:, 2]] - p[indices[:, 0]])  # 2 x area
    normals = np.zeros_like(p)
    for corner in range(3):
        np.add.at(normals, indices[:, corner], face)
    return _normalize(normals)


def ear_shell(resolution: int = 96) -> ShellMesh:
    """The ear-like shell in its local frame (+Z front, +Y up, centred on the
    mid-surface's pole). ``resolution`` is the number of segments around
    the rim (>= 12); the mesh has about 1.15 resolution^2 triangles
    (10,560 for the default)."""
    if int(resolution) != resolution or resolution < 12:
        raise ValueError(f"resolution = {resolution!r}: expected an integer >= 12")
    resolution = int(resolution)
    theta = 2 * np.pi * np.arange(resolution) / resolution
    rows = _shell_rows(resolution)
    rings = [_ring_points(rho, alpha, theta) for rho, alpha, _ in rows]
    t_pole = float(shell_thickness(0.0, 0.0))   # the pole's mid-surface point is the origin, its normal +Z
    positions = np.concatenate([[[0.0, 0.0, t_pole / 2]]] + [p for p, _ in rings] + [[[0.0, 0.0, -t_pole / 2]]])
    indices = _grid_triangles(len(rows), resolution)
    front = [np.full(resolution, on_front) for _, _, on_front in rows]
    return ShellMesh(positions=positions.astype(np.float32), indices=indices,
                     normals=vertex_normals(positions, indices).astype(np.float32),
                     front=np.concatenate([[True]] + front + [[False]]),
                     thickness=np.concatenate([[t_pole]] + [t for _, t in rings] + [[t_pole]]))


def ear_shell_mesh(resolution: int = 96):
    """(positions float32 (N, 3), indices int32 (M, 3), normals float32 (N, 3)) of ``ear_shell``."""
    shell = ear_shell(resolution)
    return shell.positions, shell.indices, shell.normals


# --------------------------------------------------------------------------------------------------------------------
# The scene


def _yaw(degrees):
    a = np.radians(degrees)
    return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])


def _placed_shell(resolution):
    """The shell's positions and normals in world space: turned by
    EAR_YAW_DEGREES about +Y, centred on x = z = 0, floating GROUND_GAP
    above the ground."""
    positions, indices, normals = ear_shell_mesh(resolution)
    rot = _yaw(EAR_YAW_DEGREES)
    p = positions.astype(np.float64) @ rot.T
    lo, hi = p.min(axis=0), p.max(axis=0)
    p -= [(lo[0] + hi[0]) / 2, lo[1] - GROUND_GAP, (lo[2] + hi[2]) / 2]
    return p.astype(np.float32), indices, (normals.astype(np.float64) @ rot.T).astype(np.float32)


def _backlight(shell_positions):
    """A sphere light behind the thin upper part of the shell, on the camera's
    line of sight through it, so that the shell hides it from the camera."""
    lo, hi = shell_positions.min(axis=0), shell_positions.max(axis=0)
    target = np.array([(lo[0] + hi[0]) / 2, lo[1] + BACKLIGHT_TARGET_HEIGHT * (hi[1] - lo[1]), (lo[2] + hi[2]) / 2])
    sight = _normalize(target - np.asarray(CAMERA["position"]))
    center = target + BACKLIGHT_DISTANCE * sight
    return {"type": "sphere", "center": center.tolist(), "radius": BACKLIGHT_RADIUS,
            "radiance": list(BACKLIGHT_RADIANCE)}


def default_scene_dict(resolution: int = 96) -> dict:
    """The default scene in the JSON scene schema, mesh arrays inline as numpy
    arrays (``resolution``: the shell's, see ``ear_shell``). A fresh dict
    each call: changing it changes nothing here."""
    positions, indices, normals = _placed_shell(resolution)
    return {
        "camera": deepcopy(CAMERA),
        "film": {"width": 512, "height": 512, "spp": 64},
        "integrator": {"type": "rtsss"},
        "materials": {"skin": deepcopy(SKIN), "ground": deepcopy(GROUND)},
        "shapes": [
            {"type": "mesh", "positions": positions, "indices": indices, "normals": normals, "material": "skin"},
            {"type": "sphere", "center": list(SPHERE_CENTER), "radius": SPHERE_RADIUS, "material": "skin"},
            {"type": "plane", "center": [0.0, 0.0, 0.0], "size": [GROUND_SIZE, GROUND_SIZE], "material": "ground"},
        ],
        "lights": [_backlight(positions), deepcopy(KEY_LIGHT), deepcopy(ENVIRONMENT)],
    }


def default_scene():
    """``rtsss.scene.Scene.from_dict(default_scene_dict())``."""
    from .scene import Scene

    return Scene.from_dict(default_scene_dict(), base_dir=".")
