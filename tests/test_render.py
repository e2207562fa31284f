"""The CPU renderer: integrator consistency, energy, lights against analytic
values, determinism. Each comparison is a z-test of the pixel mean against
its own Monte Carlo standard error (pixels are independent samples)."""

import numpy as np
import pytest
from scipy import integrate

from render_util import camera, diffuse, quad_mesh, run, sphere_mesh, subsurface

Z = 5.0


def mean_and_se(img, mask=None):
    """Mean over pixels (and channels kept) and its standard error, treating
    pixels as independent estimates."""
    x = img.reshape(-1, img.shape[-1]) if mask is None else img[mask]
    return x.mean(axis=0), x.std(axis=0, ddof=1) / np.sqrt(x.shape[0])


def assert_close(a, b, what, rel_floor=0.0):
    (ma, sa), (mb, sb) = a, b
    tol = Z * np.sqrt(sa ** 2 + sb ** 2) + rel_floor * np.abs(mb)
    assert np.all(np.abs(ma - mb) <= tol), f"{what}: {ma} vs {mb} (tol {tol})"


def sss_scene(width=48, lights=None):
    return {"camera": camera((0, 0.6, 4.0), (0, 0, 0), width, width),
            "materials": [subsurface(), diffuse()],
            "meshes": [sphere_mesh(radius=1.0), quad_mesh((0, -1, 0), 5, 1, 1)],
            "lights": lights or [{"type": "directional", "direction": [0.3, -1, -0.6], "irradiance": [3, 3, 3]},
                                 {"type": "constant", "radiance": [0.3, 0.3, 0.3]}]}


def test_rtsss_with_sss_off_equals_path():
    core = sss_scene()
    off = dict(diffusion=False, transmission=False, single_scattering=False)
    a = run(core, "rtsss", 64, seed=3, **off).color
    b = run(core, "path", 64, seed=4).color
    # Compare per pixel: the mean of the difference over the image, and per region.
    d = (a - b).reshape(-1, 3)
    assert np.all(np.abs(d.mean(0)) <= Z * d.std(0, ddof=1) / np.sqrt(d.shape[0]) + 1e-6)
    for rows in (slice(0, 16), slice(16, 32), slice(32, 48)):
        dd = (a[rows] - b[rows]).reshape(-1, 3)
        assert np.all(np.abs(dd.mean(0)) <= Z * dd.std(0, ddof=1) / np.sqrt(dd.shape[0]) + 1e-6)


@pytest.mark.parametrize("interface", ["diffuse", "index_matched", "smooth_dielectric"])
def test_randomwalk_white_furnace(interface):
    # A non-absorbing sphere (transmission_color 1 -> single-scattering albedo 1)
    # in a constant environment of radiance 1: every path that enters leaves,
    # so every pixel equals the environment.
    core = {"camera": camera((0, 0, 3.0), (0, 0, 0), 24, 24, fov=30),
            "materials": [subsurface(tc=(1, 1, 1), sc=(1, 1, 1), scale=0.25)],
            "meshes": [sphere_mesh(radius=1.0)],
            "lights": [{"type": "constant", "radiance": [1, 1, 1]}]}
    r = run(core, "randomwalk", 16, seed=5, specular=False, interface=interface, max_depth=50)
    m, se = mean_and_se(r.color)
    assert np.all(np.abs(m - 1) <= Z * se + 1e-3), f"furnace {interface}: {m} +- {se}"


def test_rtsss_components_add_up_and_are_finite():
    r = run(sss_scene(), "rtsss", 4, seed=2)
    for k in ("color", "specular", "diffusion", "transmission", "single_scattering"):
        assert np.all(np.isfinite(r.aovs[k])), k
        assert np.all(r.aovs[k] >= 0), k
    parts = sum(r.aovs[k] for k in ("specular", "diffusion", "transmission", "single_scattering"))
    # Components cover paths whose first vertex is subsurface; the rest is the floor and the sky.
    assert np.all(parts <= r.color + 1e-4)
    assert r.aovs["diffusion"].mean() > 0 and r.aovs["transmission"].mean() > 0
    assert r.aovs["single_scattering"].mean() > 0 and r.aovs["specular"].mean() > 0


def test_deterministic_and_thread_independent():
    core = sss_scene(width=24)
    a = run(core, "rtsss", 3, seed=11, threads=1).color
    b = run(core, "rtsss", 3, seed=11, threads=2).color
    c = run(core, "rtsss", 3, seed=11, threads=0).color
    assert np.array_equal(a, b) and np.array_equal(a, c)
    d = run(core, "rtsss", 3, seed=12, threads=2).color
    assert not np.array_equal(a, d)


def test_progress_and_stop():
    calls = []

    def progress(done, total):
        calls.append((done, total))
        return len(calls) < 2

    from render_util import CoreScene
    from rtsss.rendering import render
    r = render(CoreScene(sss_scene(width=16)), spp=10, integrator="path", progress=progress)
    assert r.stopped and r.spp == 2
    assert calls[0] == (16 * 16, 10 * 16 * 16)
    assert np.all(np.isfinite(r.color))


# ------------------------------------------------------------------ lights against analytic values
ALBEDO = 0.6


def plane_scene(lights, height=2.0):
    """A diffuse plane y = 0 seen from straight above through a narrow field
    of view: the pixels see a tiny patch around the origin."""
    return {"camera": camera((0, height, 0), (0, 0, 0), 16, 16, fov=1.0, up=(0, 0, -1)),
            "materials": [diffuse((ALBEDO,) * 3)],
            "meshes": [quad_mesh((0, 0, 0), 50, 0, 0)],
            "lights": lights}


def expect(scene_lights, E, spp=64, rel_floor=2e-3, **opts):
    r = run(plane_scene(scene_lights), "path", spp, seed=7, max_depth=0, **opts)
    m, se = mean_and_se(r.color)
    exp = ALBEDO / np.pi * np.asarray(E, float)
    tol = Z * se + rel_floor * np.abs(exp) + 1e-7
    assert np.all(np.abs(m - exp) <= tol), f"{scene_lights[0]['type']}: {m} vs {exp} (tol {tol})"


def test_directional_light():
    th = np.radians(30)
    expect([{"type": "directional", "direction": [np.sin(th), -np.cos(th), 0], "irradiance": [2, 1, 0.5]}],
           np.array([2, 1, 0.5]) * np.cos(th))


def test_point_light():
    expect([{"type": "point", "position": [0, 3, 0], "intensity": [9, 4.5, 1]}], np.array([9, 4.5, 1]) / 9)


def test_spot_light_inside_and_outside_cone():
    expect([{"type": "spot", "position": [0, 3, 0], "direction": [0, -1, 0], "intensity": [9, 9, 9],
             "cone_angle": 30.0, "falloff_angle": 5.0}], [1, 1, 1])
    expect([{"type": "spot", "position": [3, 3, 0], "direction": [0, -1, 0], "intensity": [9, 9, 9],
             "cone_angle": 30.0, "falloff_angle": 5.0}], [0, 0, 0])


def test_sphere_light():
    # A sphere of radiance L at distance d above the point: E = pi L (r / d)^2.
    expect([{"type": "sphere", "center": [0, 3, 0], "radius": 0.5, "radiance": [4, 4, 4]}],
           np.pi * 4 * (0.5 / 3) ** 2 * np.ones(3), spp=256)


@pytest.mark.parametrize("kind", ["constant", "envmap_uniform", "envmap_top"])
def test_environment_lights(kind):
    if kind == "constant":
        light, E = {"type": "constant", "radiance": [0.7, 0.7, 0.7]}, np.pi * 0.7
    else:
        img = np.full((32, 64, 3), 0.7, np.float32)
        E = np.pi * 0.7
        if kind == "envmap_top":  # bright upper hemisphere, black lower one
            img[16:] = 0.0
        light = {"type": "envmap", "image": img, "strength": 1.0, "rotation": 0.0}
    expect([light], E * np.ones(3), spp=256, rel_floor=5e-3)


def test_sphere_light_casts_shadows():
    # A point light whose light reaches the patch below the camera only
    # through a sphere light: the sphere blocks it, and adds its own
    # irradiance pi L (r/d)^2 cos(theta) (a sphere wholly above the horizon).
    c, r, L = np.array([1.0, 1.0, 0.0]), 0.3, 2.0
    lights = [{"type": "point", "position": [2.0, 2.0, 0.0], "intensity": [4, 4, 4]},
              {"type": "sphere", "center": c.tolist(), "radius": r, "radiance": [L, L, L]}]
    d = np.linalg.norm(c)
    E = np.pi * L * (r / d) ** 2 * (c[1] / d)
    for depth in (0, 1):
        m, se = mean_and_se(run(plane_scene(lights), "path", 256, seed=21 + depth, max_depth=depth).color)
        exp = ALBEDO / np.pi * E
        assert np.all(np.abs(m - exp) <= Z * se + 3e-3 * exp), f"depth {depth}: {m} vs {exp}"


@pytest.mark.parametrize("depth", [0, 1])
def test_several_environment_lights_add_up(depth):
    # A constant environment (0.3) plus a map bright in the upper hemisphere
    # only (0.7) plus a second constant (0.2): E = pi * 1.2 on an upward-facing
    # plane. depth 0: light sampling alone; depth 1: also BSDF-sampled rays
    # that escape, MIS-weighted against each environment's own sampling.
    img = np.full((32, 64, 3), 0.7, np.float32)
    img[16:] = 0.0
    lights = [{"type": "constant", "radiance": [0.3, 0.3, 0.3]},
              {"type": "envmap", "image": img, "strength": 1.0, "rotation": 0.0},
              {"type": "constant", "radiance": [0.2, 0.2, 0.2]}]
    r = run(plane_scene(lights), "path", 256, seed=5 + depth, max_depth=depth)
    m, se = mean_and_se(r.color)
    exp = ALBEDO / np.pi * np.pi * 1.2
    assert np.all(np.abs(m - exp) <= Z * se + 5e-3 * exp), f"{m} vs {exp}"


def test_emissive_mesh_light():
    # A square emitter of side 2a, radiance L, facing down at height h: irradiance
    # at the point below by quadrature of L cos cos' / r^2.
    a, h, L = 0.5, 2.0, 3.0
    E, _ = integrate.dblquad(lambda y, x: L * h * h / (x * x + y * y + h * h) ** 2, -a, a, -a, a)
    core_lights = []
    scene = plane_scene(core_lights)
    scene["materials"].append(diffuse((0, 0, 0)))
    scene["meshes"].append(quad_mesh((0, h, 0), a, 1, 1, facing_down=True, emission=(L, L, L)))
    scene["camera"]["position"] = [0.01, 1.0, 0.0]  # below the emitter
    r = run(scene, "path", 256, seed=9, max_depth=0)
    m, se = mean_and_se(r.color)
    exp = ALBEDO / np.pi * E
    assert np.all(np.abs(m - exp) <= Z * se + 3e-3 * exp), f"mesh light {m} vs {exp}"


@pytest.mark.parametrize("two_sided", [False, True])
def test_emitter_seen_from_its_back(two_sided):
    # The square of test_emissive_mesh_light turned to face up, away from the
    # receiver: one-sided, the receiver gets nothing; two-sided, the same
    # irradiance as when it faces down (light sampling: max_depth 0; and
    # with bounces, where BSDF-sampled rays also find its back).
    a, h, L = 0.5, 2.0, 3.0
    E, _ = integrate.dblquad(lambda y, x: L * h * h / (x * x + y * y + h * h) ** 2, -a, a, -a, a)
    scene = plane_scene([])
    scene["materials"].append(diffuse((0, 0, 0)))
    lamp = quad_mesh((0, h, 0), a, 1, 1, facing_down=False, emission=(L, L, L))
    lamp["two_sided"] = two_sided
    scene["meshes"].append(lamp)
    scene["camera"]["position"] = [0.01, 1.0, 0.0]
    exp = ALBEDO / np.pi * E if two_sided else 0.0
    for depth in (0, 2):
        m, se = mean_and_se(run(scene, "path", 256, seed=11 + depth, max_depth=depth).color)
        assert np.all(np.abs(m - exp) <= Z * se + 3e-3 * exp + 1e-6), f"depth {depth}: {m} vs {exp}"
    # Seen directly from below, its back shows its radiance only when two-sided.
    scene["camera"]["position"], scene["camera"]["look_at"] = [0.0, 0.5, 0.01], [0.0, 3.0, 0.0]
    r = run(scene, "path", 4, seed=3, max_depth=0)
    centre = r.aovs["emission"][4:-4, 4:-4].mean()
    assert centre == pytest.approx(L if two_sided else 0.0, abs=1e-5)


def test_mis_direct_and_indirect_agree():
    # With one bounce allowed, the area light is found by both strategies and
    # MIS-combined; with none, by light sampling alone: same expectation.
    lights = [{"type": "sphere", "center": [0, 3, 0], "radius": 0.8, "radiance": [2, 2, 2]}]
    a = run(plane_scene(lights), "path", 256, seed=1, max_depth=0).color
    b = run(plane_scene(lights), "path", 256, seed=2, max_depth=1).color
    assert_close(mean_and_se(a), mean_and_se(b), "MIS vs NEE only", rel_floor=2e-3)


def test_bad_options():
    core = sss_scene(width=8)
    with pytest.raises(ValueError, match="integrator = 'nope'"):
        run(core, "nope", 1)
    with pytest.raises(ValueError, match="spp = 0 is out of range"):
        run(core, "path", 0)
    with pytest.raises(ValueError, match="unknown integrator option"):
        run(core, "path", 1, bogus=True)
    with pytest.raises(ValueError, match="index_matched"):
        run(core, "rtsss", 1, interface="index_matched")
    bad = sss_scene(width=8)
    bad["meshes"][0]["material"] = 7
    with pytest.raises(ValueError, match=r"meshes\[0\]\.material = 7"):
        run(bad, "path", 1)
    bad = sss_scene(width=8)
    bad["camera"]["width"] = 0
    with pytest.raises(ValueError, match="camera.width"):
        run(bad, "path", 1)


def test_texture_orientation_and_lookup():
    # A quad facing the camera with uv (0,0) bottom-left, (1,1) top-right and a
    # texture whose top half (rows 0..7, v > 0.5) is red and bottom half green:
    # the upper half of the image must be red (OBJ convention, v up).
    tex = np.zeros((16, 16, 3), np.float32)
    tex[:8] = (1, 0, 0)
    tex[8:] = (0, 1, 0)
    quad = {"positions": np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32),
            "indices": np.array([[0, 1, 2], [0, 2, 3]], np.int32), "normals": None,
            "uvs": np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32), "material": 0, "object": 0,
            "emission": [0, 0, 0]}
    core = {"camera": camera((0, 0, 3), (0, 0, 0), 16, 16, fov=30),
            "materials": [{"type": "diffuse", "color": [0.5, 0.5, 0.5], "texture": tex}],
            "meshes": [quad], "lights": [{"type": "constant", "radiance": [1, 1, 1]}]}
    r = run(core, "path", 16, max_depth=0)
    top, bottom = r.color[2:6].mean((0, 1)), r.color[10:14].mean((0, 1))
    assert top[0] > 0.9 and top[1] < 0.05, top
    assert bottom[1] > 0.9 and bottom[0] < 0.05, bottom
    assert np.allclose(r.aovs["albedo"][2:6].mean((0, 1)), [1, 0, 0], atol=1e-3)


def test_textured_subsurface_matches_constant_colour():
    # A transmission_color texture of one constant colour must render like that
    # colour given as a number: the per-point coefficients and profile (rebuilt
    # from the texture at each shading point) equal the material's own.
    core = sss_scene(width=24)
    s = trimesh_sphere_uv()
    core["meshes"][0] = s
    tex = np.empty((8, 8, 3), np.float32)
    tex[:] = core["materials"][0]["transmission_color"]
    plain = run(core, "rtsss", 64, seed=1, specular=False)
    core["materials"][0] = dict(core["materials"][0], transmission_texture=tex)
    textured = run(core, "rtsss", 64, seed=2, specular=False)
    d = (plain.color - textured.color).reshape(-1, 3)
    assert np.all(np.abs(d.mean(0)) <= Z * d.std(0, ddof=1) / np.sqrt(d.shape[0]) + 1e-6)


def trimesh_sphere_uv():
    """A UV sphere (latitude-longitude), so that textures apply."""
    n_lat, n_lon = 24, 48
    th = np.linspace(0, np.pi, n_lat + 1)
    ph = np.linspace(0, 2 * np.pi, n_lon + 1)
    T, P = np.meshgrid(th, ph, indexing="ij")
    pos = np.stack([np.sin(T) * np.cos(P), np.cos(T), -np.sin(T) * np.sin(P)], -1).reshape(-1, 3)
    uv = np.stack([P / (2 * np.pi), 1 - T / np.pi], -1).reshape(-1, 2)
    idx = []
    for i in range(n_lat):
        for j in range(n_lon):
            a, b = i * (n_lon + 1) + j, (i + 1) * (n_lon + 1) + j
            idx += [[a, b, a + 1], [a + 1, b, b + 1]]
    idx = np.array(idx, np.int32)
    # drop degenerate pole triangles
    p = pos[idx]
    area = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    idx = idx[area > 1e-9]
    return {"positions": pos.astype(np.float32), "indices": idx, "normals": pos.astype(np.float32),
            "uvs": uv.astype(np.float32), "material": 0, "object": 0, "emission": [0.0, 0.0, 0.0]}


def test_a_large_max_radius_renders_what_the_profile_holds(rng):
    """Found in review: max_radius far beyond the profile's extent (a unit sphere, mean free path 0.01) made
    the image 6% dark at 1e3 and 5-20x too bright at 1e5-1e6: the density's 1/r floor (1e-7 r_max) and the
    subtracted profile's quadrature nodes lay beyond the profile's core, and probes starting that far away
    lost the precision it needs. A radius beyond the support (64 d) is now taken at the support: every
    such radius renders the same image, and that image is the default's within 5 standard errors."""
    core = {"camera": camera((0, 0, 4.0), (0, 0, 0), 16, 16, fov=30),
            "materials": [subsurface(tc=(0.8, 0.5, 0.3), sc=(1, 1, 1), scale=0.01)],
            "meshes": [sphere_mesh(radius=1.0)], "lights": [{"type": "constant", "radiance": [1, 1, 1]}]}
    seed = int(rng.integers(2**62))
    wide = [run(core, "rtsss", 16, seed=seed, specular=False, max_radius=r).color for r in (1.0, 1e3, 1e6, 1e8)]
    assert all(np.array_equal(w, wide[0]) for w in wide[1:])
    default = run(core, "rtsss", 16, seed=seed + 1, specular=False).color
    assert_close(mean_and_se(wide[0]), mean_and_se(default), "max_radius 1e6 against the default")
