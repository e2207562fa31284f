"""The Mitsuba 3 exporter (rtsss.export, docs/mitsuba.md): conventions
checked by rendering the same scene in both renderers.

Every comparison is ours against Mitsuba's ``scalar_rgb`` renders of the
exported scene, several independent seeds (batches) each, and every bound is
a z-score against the two renders' batch standard errors: the difference of
the means over a region (or the whole image) must lie within Z standard
errors of the difference. Nothing is tuned to a measured difference.
Skipped when mitsuba is not installed (it is in the test extra).
"""

from __future__ import annotations

import math
import subprocess
import sys
import warnings

import numpy as np
import pytest

mi = pytest.importorskip("mitsuba", reason="mitsuba (the test extra) is not installed")
mi.set_variant("scalar_rgb")

import rtsss  # noqa: E402
from rtsss.export import to_mitsuba, write_mitsuba_xml  # noqa: E402
from rtsss.scene import Scene  # noqa: E402

Z = 5.0        # standard errors allowed (many regions x channels per test; a false alarm at 5 sigma is ~1e-6 each)
BATCHES = 4    # independent seeds per renderer


def ours(scene, spp, integrator="path", **opts):
    imgs = [rtsss.render(scene, spp=spp, integrator=integrator, seed=100 + i, threads=2, **opts).color
            for i in range(BATCHES)]
    return np.asarray(imgs, np.float64)


def theirs(scene, spp, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        d = to_mitsuba(scene, spp=spp, **kw)
    s = mi.load_dict(d)
    return np.asarray([np.array(mi.render(s, seed=7 + i)) for i in range(BATCHES)], np.float64)


def regions(imgs, n=4):
    """(batches, n*n, 3): the mean of each cell of an n x n grid."""
    b, h, w, c = imgs.shape
    ys, xs = np.array_split(np.arange(h), n), np.array_split(np.arange(w), n)
    return np.stack([imgs[:, y][:, :, x].mean(axis=(1, 2)) for y in ys for x in xs], axis=1)


def zscores(a, b):
    """Differences of the batch means over their standard error, per cell and channel."""
    ma, mb = a.mean(axis=0), b.mean(axis=0)
    se = np.sqrt(a.var(axis=0, ddof=1) / len(a) + b.var(axis=0, ddof=1) / len(b))
    se = np.maximum(se, 1e-5 * np.abs(mb) + 1e-12)  # noise-free cells (a uniform sky): float32 rounding only
    return (ma - mb) / se, ma, mb, se


def assert_agree(a, b, what, grid=4):
    z, ma, mb, se = zscores(regions(a, grid), regions(b, grid))
    lit = mb > 1e-3 * mb.max()
    za = np.abs(z[lit])
    assert za.max() < Z, (f"{what}: ours vs Mitsuba differ by {za.max():.1f} standard errors; "
                          f"worst cell ours {ma[lit][za.argmax()]:.4f} Mitsuba {mb[lit][za.argmax()]:.4f}")
    tot_a, tot_b = a.mean(axis=(1, 2, 3)), b.mean(axis=(1, 2, 3))
    return tot_a.mean() / tot_b.mean() - 1.0


def diffuse_sphere_scene(light, width=32, height=32, color=(0.8, 0.6, 0.4)):
    s = Scene()
    s.add_material("d", "diffuse", color=color)
    s.add_shape("sphere", center=(0, 0, 0), radius=1.0, material="d", subdivisions=4)
    s.add_light(**light)
    s.set_camera(position=(0, 0, 4), look_at=(0, 0, 0), fov=34)
    s.set_film(width, height, 16)
    s.set_integrator("path", max_depth=4)
    return s


# ------------------------------------------------------------------------------------------------ conventions
def test_image_orientation():
    """Asymmetric scene: a big sphere up-right, a small one down-left, under a constant sky. Mirrored
    or flipped images would put the dark (covered) pixels elsewhere."""
    s = Scene()
    s.add_material("black", "diffuse", color=0.0)
    s.add_shape("sphere", center=(0.5, 0.3, 0), radius=0.45, material="black", subdivisions=4)
    s.add_shape("sphere", center=(-0.9, -0.55, 0), radius=0.2, material="black", subdivisions=3)
    s.add_light("constant", radiance=1.0)
    s.set_camera(position=(0, 0, 4), look_at=(0, 0, 0), fov=36)
    s.set_film(40, 30, 8)
    a, b = ours(s, 8), theirs(s, 8)
    assert_agree(a, b, "orientation", grid=5)
    # The centroid of the covered pixels is the same (within a pixel), up and to the right in ours.
    def centroid(imgs):
        c = 1 - imgs.mean(axis=(0, 3))
        yy, xx = np.mgrid[:c.shape[0], :c.shape[1]]
        return np.array([(c * yy).sum(), (c * xx).sum()]) / c.sum()
    ca, cb = centroid(a), centroid(b)
    assert ca[0] < 15 and ca[1] > 20 and np.hypot(*(ca - cb)) < 1.0, (ca, cb)


def test_fov_object_at_the_frame_edge():
    """A wide film (so the vertical and horizontal angles differ) and two black spheres centred on
    the top and the right edge of our frustum: half of each is in frame, in both renderers only if
    Mitsuba's fov is taken as vertical (fov_axis)."""
    fov, w, h = 40.0, 48, 24
    ty = math.tan(math.radians(fov / 2))
    tx = ty * w / h
    d = 5.0
    s = Scene()
    s.add_material("black", "diffuse", color=0.0)
    s.add_shape("sphere", center=(0, ty * d, -d + 4), radius=0.4, material="black", subdivisions=4)
    s.add_shape("sphere", center=(tx * d, 0, -d + 4), radius=0.4, material="black", subdivisions=4)
    s.add_light("constant", radiance=1.0)
    s.set_camera(position=(0, 0, 4), look_at=(0, 0, 0), fov=fov)
    s.set_film(w, h, 8)
    a, b = ours(s, 8), theirs(s, 8)
    assert_agree(a, b, "fov")
    covered = (1 - b.mean(axis=0)[..., 0]).sum()
    assert covered > 0.3 * 2 * 0.5 * math.pi * (0.4 / (2 * ty * d) * h) ** 2  # the half spheres are in Mitsuba's frame


def test_envmap_texel_lands_on_the_same_pixel():
    """One bright texel of a coarse map, rotated, seen by a camera looking near it: the same pixels
    light up (and the dim rest of the map agrees)."""
    img = np.full((8, 16, 3), 0.05, np.float32)
    y, x, rot = 2, 5, 37.0
    img[y, x] = (4.0, 2.0, 1.0)
    u, v = (x + 0.5) / 16, (y + 0.5) / 8
    phi, th = (u - 0.5) * 2 * math.pi, v * math.pi
    dl = np.array([math.sin(th) * math.sin(phi), math.cos(th), -math.sin(th) * math.cos(phi)])
    c, sn = math.cos(math.radians(rot)), math.sin(math.radians(rot))
    dw = np.array([c * dl[0] + sn * dl[2], dl[1], -sn * dl[0] + c * dl[2]])  # docs/core-scene.md: about +Y
    off = np.cross(dw, [0, 1, 0])
    look = dw + 0.25 * off / np.linalg.norm(off) + np.array([0, 0.1, 0])  # the texel off the image centre
    s = Scene()
    s.add_material("d", "diffuse", color=0.5)
    s.add_shape("sphere", center=(0, -1000, 0), radius=1.0, material="d", subdivisions=0)  # out of view
    s.add_light("envmap", image=img, strength=2.0, rotation=rot)
    s.set_camera(position=(0, 0, 0), look_at=tuple(look), fov=60)
    s.set_film(32, 32, 8)
    a, b = ours(s, 8), theirs(s, 8)
    assert_agree(a, b, "envmap texel", grid=8)
    pa = np.unravel_index(a.mean(axis=0)[..., 0].argmax(), (32, 32))
    pb = np.unravel_index(b.mean(axis=0)[..., 0].argmax(), (32, 32))
    assert a.mean(axis=0)[..., 0].max() > 1.0 and np.hypot(*np.subtract(pa, pb)) <= 2, (pa, pb)


ENV = np.concatenate([np.full((4, 16, 3), (1.0, 0.8, 0.6)), np.full((4, 16, 3), (0.2, 0.3, 0.4))]).astype(np.float32)
ENV[1, 3] = (30.0, 20.0, 10.0)  # a sun
LIGHTS = {
    "directional": dict(type="directional", direction=(-0.5, -0.6, -0.7), irradiance=(2.0, 1.5, 1.0)),
    "point": dict(type="point", position=(1.5, 2.0, 2.5), intensity=(8.0, 6.0, 4.0)),
    "spot": dict(type="spot", position=(0.5, 2.5, 2.0), look_at=(0.2, 0.1, 0.0), intensity=(9.0, 7.0, 5.0),
                 cone_angle=18.0, falloff_angle=0.0),
    "sphere": dict(type="sphere", center=(1.8, 1.8, 1.5), radius=0.5, radiance=(3.0, 2.0, 1.0)),
    "constant": dict(type="constant", radiance=(1.0, 0.7, 0.5)),
    "envmap": dict(type="envmap", image=ENV, strength=1.5, rotation=60.0),
}


@pytest.mark.parametrize("name", list(LIGHTS))
def test_light_on_a_diffuse_sphere(name):
    s = diffuse_sphere_scene(LIGHTS[name])
    rel = assert_agree(ours(s, 16), theirs(s, 16), name)
    print(f"{name}: ours / Mitsuba - 1 = {100 * rel:+.2f}%")


def test_emissive_mesh_on_a_diffuse_sphere():
    s = diffuse_sphere_scene(dict(type="constant", radiance=0.0))
    s.add_shape("plane", size=(3.0, 3.0), material="d", emission=(4.0, 3.0, 2.0),
                transform={"rotate": [180, 0, 0], "translate": [0.5, 1.5, 0.5]})
    rel = assert_agree(ours(s, 64), theirs(s, 64), "emissive mesh")
    print(f"emissive mesh: ours / Mitsuba - 1 = {100 * rel:+.2f}%")


# ------------------------------------------------------------------------------------------------ subsurface
def subsurface_scene(ior):
    s = Scene()
    s.add_material("wax", "subsurface", transmission_color=(0.8, 0.5, 0.3), scattering_color=(1.0, 0.5, 0.25),
                   scale=0.25, anisotropy=0.3, roughness=0.3, ior=ior)
    s.add_shape("sphere", center=(0, 0, 0), radius=1.0, material="wax", subdivisions=4)
    s.add_light("constant", radiance=(1.0, 1.0, 1.0))
    s.add_light("sphere", center=(2.5, 2.5, 1.0), radius=0.6, radiance=(4.0, 4.0, 4.0))
    s.set_camera(position=(0, 0, 4), look_at=(0, 0, 0), fov=34)
    s.set_film(24, 24, 16)
    return s


@pytest.mark.parametrize("interface", ["index_matched", "smooth_dielectric"])
def test_subsurface_medium(interface):
    """The walk and Mitsuba's volpath see one medium (sigma_t, albedo from lib.compute_coefficients
    for the interface's ior, HG g) behind the same boundary (null or dielectric)."""
    s = subsurface_scene(1.0 if interface == "index_matched" else 1.4)
    a = ours(s, 16, "randomwalk", interface=interface, specular=False, max_depth=64)
    b = theirs(s, 16, interface=interface)
    rel = assert_agree(a, b, interface, grid=3)
    print(f"subsurface {interface}: ours / Mitsuba - 1 = {100 * rel:+.2f}%")


@pytest.mark.parametrize("roughness,colour", [(0.0, (1.0, 1.0, 1.0)), (0.0, (0.4, 0.7, 0.95)), (0.3, (0.6, 0.8, 1.0))])
def test_glass_sphere(roughness, colour):
    """A dielectric (glass) sphere on a diffuse floor, under a sky and a sphere light: Mitsuba's (rough)dielectric
    with its absorbing interior (volpath) and ours see the same object, refraction, caustic and shadow."""
    s = Scene()
    s.add_material("glass", "dielectric", ior=1.5, roughness=roughness, attenuation_color=colour,
                   attenuation_distance=1.0)
    s.add_material("floor", "diffuse", color=(0.6, 0.6, 0.6))
    s.add_shape("sphere", center=(0, 0, 0), radius=1.0, material="glass", subdivisions=4)
    s.add_shape("plane", center=(0, -1.0, 0), size=(8, 8), material="floor")
    s.add_light("constant", radiance=(0.5, 0.5, 0.5))
    s.add_light("sphere", center=(2.0, 3.0, 1.5), radius=0.8, radiance=(6.0, 6.0, 6.0))
    s.set_camera(position=(0, 1.0, 4), look_at=(0, -0.2, 0), fov=40)
    s.set_film(24, 24, 64)
    a = ours(s, 64, "path", max_depth=32)
    b = theirs(s, 64, max_depth=34)
    rel = assert_agree(a, b, f"glass roughness {roughness}", grid=3)
    print(f"glass roughness {roughness} colour {colour}: ours / Mitsuba - 1 = {100 * rel:+.2f}%")


# ------------------------------------------------------------------------------------------------ files and warnings
def rich_scene(tmp_path):
    s = diffuse_sphere_scene(LIGHTS["spot"], 16, 12)
    for name in ("directional", "point", "sphere", "envmap"):
        s.add_light(**LIGHTS[name])
    s.add_material("gold", "conductor", color=(1.0, 0.8, 0.4), roughness=0.3)
    s.add_material("red", "plastic", color=(0.7, 0.1, 0.1), roughness=0.2, ior=1.5)
    s.add_material("skin", "subsurface", scale=0.1)
    s.add_shape("sphere", center=(1.5, 0, 0), radius=0.3, material="gold", subdivisions=2)
    s.add_shape("sphere", center=(-1.5, 0, 0), radius=0.3, material="red", subdivisions=2)
    s.add_shape("sphere", center=(0, -1.5, 0), radius=0.3, material="skin", subdivisions=2)
    s.add_shape("plane", size=(0.5, 0.5), material="d", emission=2.0, transform={"translate": [0, 2, 0]})
    return s


def test_xml_renders_like_the_dict(tmp_path):
    """The XML file (PLY meshes, PFM images) is the same scene as the dict: same seed, same image."""
    s = rich_scene(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        paths, _ = write_mitsuba_xml(s, tmp_path / "scene.xml", spp=4, interface="rough_dielectric")
        d = to_mitsuba(s, spp=4, interface="rough_dielectric")
    assert paths[0].exists() and all(p.exists() for p in paths)
    a = np.array(mi.render(mi.load_file(str(paths[0])), seed=3))
    b = np.array(mi.render(mi.load_dict(d), seed=3))
    assert a.shape == b.shape == (12, 16, 3)
    assert np.allclose(a, b, rtol=1e-4, atol=1e-5), np.abs(a - b).max()
    with pytest.raises(ValueError, match="already exists"):
        write_mitsuba_xml(s, tmp_path / "scene.xml")


def test_approximations_warn():
    s = Scene()
    s.add_material("gold", "conductor", color=0.9, roughness=0.3)
    s.add_material("skin", "subsurface")
    s.add_shape("sphere", material="gold")
    s.add_shape("sphere", center=(3, 0, 0), material="skin")
    s.add_light("spot", position=(0, 3, 0), direction=(0, -1, 0), intensity=1.0, cone_angle=30, falloff_angle=5)
    with pytest.warns(RuntimeWarning) as rec:
        d = to_mitsuba(s, interface="diffuse")
    text = "\n".join(str(w.message) for w in rec)
    for what in ("conductor", "interface 'diffuse'", "falloff_angle = 5"):
        assert what in text, text
    assert d["shape_1"]["bsdf"]["type"] == "null" and d["shape_1"]["interior"]["type"] == "homogeneous"
    with pytest.raises(ValueError, match="interface = 'glass'"):
        to_mitsuba(s, interface="glass")


def test_cli_export(tmp_path):
    scene = tmp_path / "s.json"
    scene.write_text('{"shapes": [{"type": "sphere", "material": "m"}], "materials": {"m": {"type": "diffuse"}},'
                     ' "lights": [{"type": "constant", "radiance": 1}]}')
    out = tmp_path / "out" / "s.xml"
    cmd = [sys.executable, "-m", "rtsss.cli", "export", "--mitsuba", str(scene), "-o", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0 and out.exists() and (tmp_path / "out" / "s_meshes" / "mesh_0.ply").exists(), r.stderr
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.startswith("rtsss: error: ") and "already exists" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    r = subprocess.run(cmd + ["--force"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    r = subprocess.run(cmd + ["--force", "--interface", "glass"], capture_output=True, text=True)
    assert r.returncode == 2 and "interface = 'glass'" in r.stderr
    img = np.array(mi.render(mi.load_file(str(out)), spp=4))
    assert img.shape == (512, 512, 3) and 0.2 < img.mean() < 1.0


def test_length_scale_keeps_the_image():
    """length_scale multiplies every length (and point/spot intensities by its square): same image."""
    s = diffuse_sphere_scene(LIGHTS["point"])
    s.add_light(**LIGHTS["spot"])
    s.add_light(**LIGHTS["sphere"])
    rel = assert_agree(ours(s, 16), theirs(s, 16, length_scale=100.0), "length_scale 100")
    print(f"length_scale 100: ours / Mitsuba - 1 = {100 * rel:+.2f}%")
