"""rtsss.default_scene: the ear-like shell's geometry and the scene around it."""

import importlib.util

import numpy as np
import pytest

from rtsss import default_scene as ds

trimesh = pytest.importorskip("trimesh")

MM = 1e-3


@pytest.fixture(scope="module")
def shell():
    return ds.ear_shell()


@pytest.fixture(scope="module")
def scene_dict():
    return ds.default_scene_dict()


def first_hit(origins, directions, triangles, chunk=128):
    """Distance along each ray to the first triangle it hits (inf: none);
    brute-force Moller-Trumbore, so the test needs no ray-casting backend."""
    v0, e1, e2 = triangles[:, 0], triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]
    out = np.full(len(origins), np.inf)
    for s in range(0, len(origins), chunk):
        o, d = origins[s:s + chunk, None, :], directions[s:s + chunk, None, :]
        p = np.cross(d, e2)
        det = np.sum(e1 * p, axis=-1)
        inv = 1.0 / np.where(np.abs(det) < 1e-30, np.nan, det)
        tv = o - v0
        u = np.sum(tv * p, axis=-1) * inv
        q = np.cross(tv, e1)
        v = np.sum(d * q, axis=-1) * inv
        t = np.sum(e2 * q, axis=-1) * inv
        hit = (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
        out[s:s + chunk] = np.where(hit, t, np.inf).min(axis=1)
    return out


# --------------------------------------------------------------------------------------------------------------------
# The shell


@pytest.mark.parametrize("resolution", [12, 13, 48, 96, 128])
def test_shell_is_closed_and_outward(resolution):
    positions, indices, normals = ds.ear_shell_mesh(resolution)
    assert positions.dtype == np.float32 and normals.dtype == np.float32 and indices.dtype == np.int32
    mesh = trimesh.Trimesh(positions, indices, process=False)
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    assert len(trimesh.Trimesh(positions, indices).vertices) == len(positions)  # no duplicate positions
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1, atol=1e-6)
    # Smooth vertex normals agree with the faces around them (at useful resolutions).
    corner_dots = np.sum(normals[indices] * mesh.face_normals[:, None, :], axis=-1)
    assert corner_dots.min() > (0.9 if resolution >= 96 else 0.1)


def test_shell_size_and_triangle_count(shell):
    assert 5_000 <= len(shell.indices) <= 20_000
    extents = shell.positions.max(axis=0) - shell.positions.min(axis=0)
    assert 0.055 < extents[1] < 0.07        # about 6 cm tall
    assert 0.030 < extents[0] < 0.040       # about 3.5 cm wide
    assert 0.005 < extents[2] < 0.03        # curved: a shallow cup, not flat, not a bowl


def test_thickness_design_range(shell):
    assert shell.thickness.min() == pytest.approx(ds.THICKNESS_MIN)
    assert shell.thickness.max() == pytest.approx(ds.THICKNESS_MAX)
    rho, theta = np.meshgrid(np.linspace(0, 1, 50), np.linspace(0, 2 * np.pi, 50))
    t = ds.shell_thickness(rho, theta)
    assert np.all((t >= ds.THICKNESS_MIN - 1e-12) & (t <= ds.THICKNESS_MAX + 1e-12))


def test_measured_thickness(shell):
    """Rays from the front face along -normal find the back face at the designed
    thickness: 1 mm over the top, 6 mm at the bottom (every 3rd front vertex)."""
    p = shell.positions.astype(np.float64)
    n = shell.normals.astype(np.float64)
    sample = np.flatnonzero(shell.front)[::3]
    start = p[sample] - 1e-7 * n[sample]
    measured = first_hit(start, -n[sample], p[shell.indices]) + 1e-7
    assert np.all(np.isfinite(measured))
    assert np.all((measured > 0.8 * MM) & (measured < 7 * MM))
    assert measured.min() < 1.5 * MM and measured.max() > 5 * MM
    np.testing.assert_allclose(measured, shell.thickness[sample], rtol=0.05)
    # The thin part is the upper part.
    height = p[sample, 1]
    assert np.all(measured[height > np.percentile(height, 70)] < 1.5 * MM)


def test_bad_resolution():
    for bad in (0, 11, 2.5, -96):
        with pytest.raises(ValueError, match="resolution"):
            ds.ear_shell(bad)


# --------------------------------------------------------------------------------------------------------------------
# The scene


def test_scene_dict_contents(scene_dict):
    assert scene_dict["film"] == {"width": 512, "height": 512, "spp": 64}
    assert scene_dict["integrator"]["type"] == "rtsss"
    skin = scene_dict["materials"]["skin"]
    assert skin["type"] == "subsurface"
    assert skin["transmission_color"] == [0.85, 0.55, 0.45]
    mfp = np.multiply(skin["scattering_color"], skin["scale"])
    assert 2 * MM < mfp[0] < 6 * MM and mfp[0] > mfp[1] > mfp[2]   # red travels furthest, a few mm
    assert (skin["roughness"], skin["ior"], skin["anisotropy"]) == (0.45, 1.4, 0.0)
    assert scene_dict["materials"]["ground"]["type"] == "diffuse"
    assert [s["type"] for s in scene_dict["shapes"]] == ["mesh", "sphere", "plane"]
    ground = scene_dict["shapes"][2]
    assert ground["material"] == "ground" and ground["center"] == [0.0, 0.0, 0.0] and min(ground["size"]) >= 1.0
    assert {light["type"] for light in scene_dict["lights"]} == {"sphere", "directional", "constant"}
    for shape in scene_dict["shapes"]:
        assert shape["material"] in scene_dict["materials"]


def test_objects_rest_on_the_ground(scene_dict):
    shell = scene_dict["shapes"][0]["positions"]
    assert 0 < shell[:, 1].min() < 1 * MM
    sphere = scene_dict["shapes"][1]
    assert 0 < sphere["center"][1] - sphere["radius"] < 1 * MM
    # The shell and the sphere don't touch.
    gap = np.linalg.norm(shell - np.asarray(sphere["center"]), axis=1).min() - sphere["radius"]
    assert gap > 5 * MM


def test_backlight_is_behind_the_thin_part_and_hidden(scene_dict):
    """The sphere light lies behind the shell as seen from the camera, and every
    line of sight to it (its centre and outline) is blocked by the shell's thin
    upper part: the camera sees light coming through the shell, not the lamp."""
    camera = np.asarray(scene_dict["camera"]["position"])
    shell = scene_dict["shapes"][0]
    p = shell["positions"].astype(np.float64)
    light = next(light for light in scene_dict["lights"] if light["type"] == "sphere")
    center, radius = np.asarray(light["center"]), light["radius"]
    shell_center = (p.min(axis=0) + p.max(axis=0)) / 2
    view = (shell_center - camera) / np.linalg.norm(shell_center - camera)
    to_light = center - shell_center
    assert np.dot(to_light, view) > 0.05                        # behind the shell
    assert np.dot(to_light, view) / np.linalg.norm(to_light) > np.cos(np.radians(30))
    assert center[1] > shell_center[1]                           # and above its middle
    # Lines of sight to the centre and 8 outline points.
    side = np.cross(view, [0, 1, 0])
    side /= np.linalg.norm(side)
    up = np.cross(side, view)
    angles = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    targets = np.vstack([center, center + 1.05 * radius * (np.cos(angles)[:, None] * side
                                                            + np.sin(angles)[:, None] * up)])
    d = targets - camera
    dist = np.linalg.norm(d, axis=1)
    hit = first_hit(np.broadcast_to(camera, d.shape), d / dist[:, None], p[shell["indices"]])
    assert np.all(hit < dist - radius)
    hit_height = camera[1] + hit * (d[:, 1] / dist)
    assert np.all(hit_height > p[:, 1].min() + 0.5 * (p[:, 1].max() - p[:, 1].min()))


def test_camera_frames_both_objects(scene_dict):
    """Both objects project inside the frame (with a margin)."""
    cam = scene_dict["camera"]
    eye, at = np.asarray(cam["position"]), np.asarray(cam["look_at"])
    f = (at - eye) / np.linalg.norm(at - eye)
    r = np.cross(f, cam["up"])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    sphere = scene_dict["shapes"][1]
    points = np.vstack([scene_dict["shapes"][0]["positions"],
                        np.asarray(sphere["center"]) + sphere["radius"] * np.vstack([np.eye(3), -np.eye(3)])])
    rel = points - eye
    depth = rel @ f
    tan_half = np.tan(np.radians(cam["fov"]) / 2)
    assert np.all(np.abs(rel @ r / depth) < 0.95 * tan_half)
    assert np.all(np.abs(rel @ u / depth) < 0.95 * tan_half)


@pytest.mark.skipif(importlib.util.find_spec("rtsss.scene") is None, reason="rtsss.scene is not written yet")
def test_loads_through_scene_from_dict(tmp_path):
    from rtsss.scene import Scene

    scene = Scene.from_dict(ds.default_scene_dict(), base_dir=tmp_path)
    assert (scene.width, scene.height, scene.spp) == (512, 512, 64)
    assert isinstance(scene.info(), str) and scene.info()
    scene = ds.default_scene()
    assert (scene.width, scene.height, scene.spp) == (512, 512, 64)
