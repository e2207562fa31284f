"""Triangle-mesh geometry: affine transforms, mesh clean-up and checks,
closure and volume, and the primitive shapes (icosphere, quad).

Rule: computations on arrays of positions, normals, UVs and indices belong
here; reading them from a scene dict or a file does not (schema.py,
files.py).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..options import MAX_COORDINATE
from ._messages import _error, _invalid


class _Geometry(NamedTuple):
    """Object-space triangle mesh before validation (float64 / int64)."""
    positions: np.ndarray
    indices: np.ndarray
    normals: np.ndarray | None = None
    uvs: np.ndarray | None = None


# =================================================================== transforms
def _rotation(degrees) -> np.ndarray:
    """Euler rotation applied about X, then Y, then Z (R = Rz Ry Rx)."""
    rx, ry, rz = np.radians(degrees)

    def axis(a, i, j):
        r = np.eye(3)
        r[i, i] = r[j, j] = math.cos(a)
        r[j, i], r[i, j] = math.sin(a), -math.sin(a)
        return r

    return axis(rz, 0, 1) @ axis(ry, 2, 0) @ axis(rx, 1, 2)


def _compose(translate=None, rotate=None, scale=None) -> np.ndarray:
    """4x4 matrix applying scale, then rotate, then translate."""
    m = np.eye(4)
    m[:3, :3] = _rotation(rotate if rotate is not None else (0, 0, 0)) @ np.diag(
        scale if scale is not None else (1.0, 1.0, 1.0))
    if translate is not None:
        m[:3, 3] = translate
    return m


def _transform_geometry(m: np.ndarray, positions, normals, indices):
    """Applies the affine matrix m: positions directly, normals by the inverse
    transpose (renormalised); a mirroring m flips the winding so that faces
    keep pointing outward."""
    a = m[:3, :3]
    with np.errstate(over="ignore", invalid="ignore", under="ignore", divide="ignore"):
        # past float64 the positions become inf, which _check_world then reports (one error, no warnings)
        positions = positions @ a.T + m[:3, 3]
        if normals is not None:
            normals = unit_rows(normals @ np.linalg.inv(a))
        if np.linalg.det(a) < 0:
            indices = indices[:, ::-1].copy()
    return positions, normals, indices


def unit_rows(v) -> np.ndarray:
    """Rows of v scaled to unit length without overflow or underflow: each divided by its largest component
    first (a norm of 1e160-long or 1e-170-short vectors is inf or 0 in float64). Rows that are zero, or
    not finite, come back as NaN."""
    v = np.asarray(v, dtype=np.float64)
    rows = np.atleast_2d(v)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        big = np.max(np.abs(rows), axis=1, keepdims=True)
        w = rows / np.where(big > 0, big, np.nan)
        w = w / np.linalg.norm(w, axis=1, keepdims=True)
    return w.reshape(v.shape)


def float32_zero(v) -> bool:
    """Whether the vector v is zero as the renderer reads it (float32): 1e-300 is."""
    with np.errstate(under="ignore", over="ignore"):
        return not np.any(np.asarray(v, dtype=np.float32))


# =================================================================== mesh processing
def _check_indices(path: str, indices: np.ndarray, n_vertices: int):
    """Every index of a mesh in [0, n_vertices)."""
    bad = (indices < 0) | (indices >= n_vertices)
    if np.any(bad):
        _error(path, f"index {int(indices[bad][0])} out of range for {n_vertices} vertices")


def _check_unit_normals(path: str, normals: np.ndarray):
    """Inline normals normalised (unit_rows: 1e160-long and 1e-170-short ones too); a zero one is an error."""
    unit = unit_rows(normals)
    bad = ~np.all(np.isfinite(unit), axis=1)
    if np.any(bad):
        i = int(np.argmax(bad))
        _invalid(f"{path}[{i}]", normals[i], "a non-zero vector")
    return unit


MIN_TWICE_AREA = 1e-18   # m²: a triangle's normal squares its doubled area, which float32 must hold (FLT_MIN 1.2e-38)


def _drop_degenerate(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """The triangles with non-zero area at float32 precision: relatively (not a sliver thinner than 1e-9 of its
    longest edge) and absolutely (a doubled area of at least MIN_TWICE_AREA, whose square the renderer's
    float32 normal needs: a sphere of radius 1e-11 m rendered black, its normals NaN; found in review)."""
    p = positions.astype(np.float32).astype(np.float64)[indices]
    e1, e2, e3 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0], p[:, 2] - p[:, 1]
    twice_area = np.linalg.norm(np.cross(e1, e2), axis=1)
    longest = np.max([np.einsum("ij,ij->i", e, e) for e in (e1, e2, e3)], axis=0)
    return indices[(twice_area > 1e-9 * longest) & (twice_area >= MIN_TWICE_AREA)]


def _compact(positions, normals, uvs, indices):
    """Drops vertices no triangle uses."""
    used = np.unique(indices)
    if len(used) == len(positions):
        return positions, normals, uvs, indices
    remap = np.full(len(positions), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    pick = (lambda a: None if a is None else a[used])
    return positions[used], pick(normals), pick(uvs), remap[indices]


def closure(positions: np.ndarray, indices: np.ndarray) -> tuple[int, int]:
    """(boundary edges, non-manifold edges) of a triangle mesh after merging
    duplicate vertex positions; (0, 0) means closed (trimesh's
    ``is_watertight``: every edge shared by exactly two triangles)."""
    pos = np.ascontiguousarray(positions, dtype=np.float32) + np.float32(0)  # -0.0 -> 0.0
    _, merged = np.unique(pos, axis=0, return_inverse=True)
    tri = merged.reshape(-1)[indices]
    edges = np.sort(tri[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return int(np.sum(counts == 1)), int(np.sum(counts > 2))


def signed_volume(positions: np.ndarray, indices: np.ndarray) -> float:
    """Volume enclosed by a closed mesh; positive when faces point outward."""
    p = positions.astype(np.float64)[indices]
    return float(np.einsum("ij,ij->", p[:, 0], np.cross(p[:, 1], p[:, 2])) / 6.0)


# =================================================================== primitives
_PHI = (1 + 5 ** 0.5) / 2
_ICOSAHEDRON_V = [(-1, _PHI, 0), (1, _PHI, 0), (-1, -_PHI, 0), (1, -_PHI, 0), (0, -1, _PHI), (0, 1, _PHI),
                  (0, -1, -_PHI), (0, 1, -_PHI), (_PHI, 0, -1), (_PHI, 0, 1), (-_PHI, 0, -1), (-_PHI, 0, 1)]
_ICOSAHEDRON_F = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
                  (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5),
                  (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]


def icosphere(subdivisions: int):
    """Unit icosphere: (positions, indices, normals, uvs), outward winding.
    UVs are longitude/latitude (u = 0.5 faces +Z, v = 1 at +Y); vertices on
    the seam and at the poles are split, so the mesh is closed only after
    merging duplicate positions (which the closure check does)."""
    v = np.array(_ICOSAHEDRON_V, dtype=np.float64)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    f = np.array(_ICOSAHEDRON_F, dtype=np.int64)
    for _ in range(subdivisions):
        edges = np.sort(f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
        unique, inverse = np.unique(edges, axis=0, return_inverse=True)
        mid = v[unique].sum(axis=1)
        v = np.vstack([v, mid / np.linalg.norm(mid, axis=1, keepdims=True)])
        ab, bc, ca = (len(v) - len(unique) + inverse.reshape(-1, 3)).T
        a, b, c = f.T
        f = np.stack([np.stack(t, axis=1) for t in ((a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca))],
                     axis=1).reshape(-1, 3)
    return _split_sphere_uvs(v, f)


def _split_sphere_uvs(v: np.ndarray, f: np.ndarray):
    """Per-corner lat-long UVs with the seam and pole fixed, corners with the
    same (vertex, uv) merged again."""
    p = v[f]
    u = 0.5 + np.arctan2(p[..., 0] + 0.0, p[..., 2]) / (2 * np.pi)
    w = 0.5 + np.arcsin(np.clip(p[..., 1], -1, 1)) / np.pi
    pole = (np.abs(p[..., 0]) < 1e-12) & (np.abs(p[..., 2]) < 1e-12)
    u[pole] = np.nan
    wraps = np.nanmax(u, axis=1) - np.nanmin(u, axis=1) > 0.5
    u[wraps] = np.where(u[wraps] < 0.5, u[wraps] + 1.0, u[wraps])
    rows = np.nonzero(pole.any(axis=1))[0]
    u[rows] = np.where(pole[rows], np.nanmean(u[rows], axis=1, keepdims=True), u[rows])
    corners = np.column_stack([f.reshape(-1), u.reshape(-1), w.reshape(-1)])
    unique, inverse = np.unique(corners, axis=0, return_inverse=True)
    positions = v[unique[:, 0].astype(np.int64)]
    return positions, inverse.reshape(-1, 3), positions.copy(), unique[:, 1:]


def quad(size) -> tuple:
    """A quad in the XZ plane facing +Y: (positions, indices, normals, uvs);
    u runs along +X, v along -Z."""
    sx, sz = np.asarray(size, dtype=np.float64) / 2
    positions = np.array([(-sx, 0, sz), (sx, 0, sz), (sx, 0, -sz), (-sx, 0, -sz)])
    normals = np.tile([0.0, 1.0, 0.0], (4, 1))
    uvs = np.array([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)])
    return positions, np.array([(0, 1, 2), (0, 2, 3)]), normals, uvs


def _check_world(label: str, positions: np.ndarray):
    """Every vertex of a shape, in world space, within the coordinate bound."""
    with np.errstate(invalid="ignore", over="ignore"):
        worst = float(np.max(np.abs(positions), initial=0.0))
    if not worst <= MAX_COORDINATE:
        _error(label, f"a vertex lies at {worst:g} m from the origin along an axis (after its transform): expected "
                      f"within +-{MAX_COORDINATE:g} m (float32 ray tracing; docs/scene.md, Limits)")


FORWARD_G = 0.5   # mean_free_path_note: from this anisotropy on, a wide profile loses light on a curved object


def mean_free_path_note(material: dict, positions: np.ndarray) -> str | None:
    """A units check of a subsurface material on its object: None, or why its mean free path
    (scale x scattering_color) is out of all proportion to the object's size (the diagonal of its
    bounding box): larger than the object (millimetres typed as metres: light goes through nearly
    unscattered), or every channel under a thousandth of it (the subsurface light stays in a spot); or, with
    forward scattering, a transport mean free path over a tenth of it, where rtsss loses light (measured:
    tenth session, a unit sphere in a white furnace against the walk, -2%, -16% and -39% at anisotropy 0,
    0.5 and 0.9 for a transport mfp of 1; -7% at 0.9 for 0.3)."""
    size = float(np.linalg.norm(positions.max(axis=0) - positions.min(axis=0)))
    mfp = material["scale"] * np.asarray(material["scattering_color"], np.float64)
    if not size > 0:
        return None
    if mfp.max() > size:
        return (f"its mean free path (scale x scattering_color, up to {mfp.max():.3g} m) is larger than the object "
                f"({size:.3g} m across), so light goes through it nearly unscattered: is scale in metres? "
                f"(docs/scene.md, Subsurface materials)")
    if mfp.max() < size / 1000:
        return (f"its mean free path (scale x scattering_color, at most {mfp.max():.3g} m) is under a thousandth "
                f"of the object ({size:.3g} m across), so its subsurface light stays within a spot: is scale in "
                f"metres? (docs/scene.md, Subsurface materials)")
    g = float(material.get("anisotropy", 0.0))
    transport = mfp.max() / (1.0 - g)
    if g >= FORWARD_G and transport > size / 10:
        return (f"its transport mean free path (scale x scattering_color / (1 - anisotropy), up to {transport:.3g} m) "
                f"is over a tenth of the object ({size:.3g} m across) with forward scattering (anisotropy {g:g}): "
                f"the rtsss integrator's diffusion profile then spreads past the object's curvature and renders it "
                f"darker than the random walk (measured on a sphere: 16% at anisotropy 0.5, 39% at 0.9, for a "
                f"transport mean free path of 0.29 of its size; docs/validation.md)")
    return None


# Two ray directions of no special alignment with a mesh's axes, for the parity test of inside_closed_mesh.
_PARITY_DIRECTIONS = np.array([[0.5773, 0.5774, 0.5775], [-0.6123, 0.3536, 0.7071]])


def inside_closed_mesh(positions: np.ndarray, indices: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Which of `points` (N x 3) lie inside the closed triangle mesh (positions, indices): an odd count of
    crossings along each of two rays (Moller-Trumbore, in float64, chunked over the triangles). A point on
    the surface, or whose rays graze an edge, may come out either way. Points outside the vertices' bounding
    box are outside without a ray; the triangles are gathered only when a point is within it."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    positions = np.asarray(positions, dtype=np.float64)
    inside = np.all((points >= positions.min(0)) & (points <= positions.max(0)), axis=1)
    if not inside.any():
        return inside
    tri = positions[np.asarray(indices, dtype=np.int64)]
    for d in _PARITY_DIRECTIONS:
        d = d / np.linalg.norm(d)
        candidates = np.flatnonzero(inside)
        crossings = np.zeros(len(candidates), dtype=np.int64)
        for start in range(0, len(tri), 1 << 16):   # per chunk, what depends on the ray's direction alone
            t = tri[start:start + (1 << 16)]
            e1, e2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
            p = np.cross(d, e2)
            det = np.einsum("ij,ij->i", e1, p)
            ok = np.abs(det) > 1e-300
            inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
            for k, i in enumerate(candidates):
                s = points[i] - t[:, 0]
                u = np.einsum("ij,ij->i", s, p) * inv
                q = np.cross(s, e1)
                v = (q @ d) * inv
                dist = np.einsum("ij,ij->i", e2, q) * inv
                crossings[k] += int(np.count_nonzero(ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (dist > 0)))
        inside[candidates[crossings % 2 == 0]] = False
    return inside
