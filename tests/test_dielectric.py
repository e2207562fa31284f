"""The dielectric material (glass: a clear solid behind a GGX interface, absorbing by Beer-Lambert inside;
docs/scene.md "Materials") against exact answers: a slab's transmittance along its normal, with its internal
reflections summed, and the white furnace of a smooth glass sphere, in every integrator. Thresholds are 4 standard
errors of each render's own pixel spread (the pixels are independent estimates)."""

import numpy as np
import pytest

import rtsss
from rtsss.scene import Scene, SceneError

trimesh = pytest.importorskip("trimesh")


def slab_scene(ior, colour, distance, thickness=0.2, roughness=0.0, degrees=0.0):
    """A 1 x 1 glass slab `thickness` thick over an emitting plane of radiance 1, seen from above through a narrow
    camera `degrees` off its normal; nothing else emits, so a pixel is the slab's transmittance."""
    s = Scene()
    a = np.radians(degrees)
    s.set_camera(position=[3 * np.sin(a), 0.5 + 3 * np.cos(a), 0.001], look_at=[0, 0.5, 0], fov=2)
    s.set_film(width=8, height=8, spp=64)
    s.add_material("glass", type="dielectric", ior=ior, roughness=roughness, attenuation_color=colour,
                   attenuation_distance=distance)
    s.add_material("black", type="diffuse", color=[0, 0, 0])
    box = trimesh.creation.box((1.0, thickness, 1.0))
    box.apply_translation([0, 0.5, 0])
    s.add_shape("mesh", positions=box.vertices, indices=box.faces, material="glass")
    s.add_shape("plane", center=[0, 0, 0], size=[4, 4], material="black", emission=[1, 1, 1])
    return s


def fresnel(cos_i, eta):
    """Unpolarised Fresnel reflectance from the side of index 1 into index eta (the renderer's, as pbrt-v4's and
    Mitsuba 3's RGB modes: the mean of s and p at each crossing, no polarisation carried between them)."""
    sin_t2 = (1 - cos_i * cos_i) / (eta * eta)
    cos_t = np.sqrt(1 - sin_t2)
    rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t)
    rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    return 0.5 * (rs * rs + rp * rp), cos_t


def exact_transmittance(ior, colour, distance, thickness=0.2, degrees=0.0):
    """Through a smooth slab at `degrees` from its normal: (1 - R)^2 tau / (1 - R^2 tau^2), the series of its
    internal reflections (the inside face reflects what the outside one does, R at the refracted angle from
    inside being R at the incident one from outside), tau = colour^(chord / distance), the chord being the
    thickness over the refracted cosine."""
    r, cos_t = fresnel(np.cos(np.radians(degrees)), ior)
    tau = np.asarray(colour, float) ** (thickness / cos_t / distance)
    return (1 - r) ** 2 * tau / (1 - r * r * tau * tau)


def mean_and_se(result):
    px = result.color.reshape(-1, 3).astype(np.float64)
    return px.mean(axis=0), px.std(axis=0, ddof=1) / np.sqrt(len(px))


@pytest.mark.parametrize("ior,colour,degrees", [(1.5, (1.0, 1.0, 1.0), 0.0), (1.5, (0.5, 0.7, 0.9), 0.0),
                                                (1.33, (0.3, 0.6, 1.0), 0.0), (1.5, (1.0, 1.0, 1.0), 70.0),
                                                (1.5, (0.5, 0.7, 0.9), 55.0)])
def test_a_glass_slab_transmits_what_its_fresnel_series_and_beer_lambert_say(ior, colour, degrees):
    r = rtsss.render(slab_scene(ior, colour, 0.5, degrees=degrees), spp=1024, integrator="path", seed=11,
                     max_depth=64)
    got, se = mean_and_se(r)
    want = exact_transmittance(ior, colour, 0.5, degrees=degrees)
    assert np.all(np.abs(got - want) < 4 * se + 1e-6), (got, want, se)


@pytest.mark.parametrize("integrator", ["path", "rtsss", "randomwalk"])
def test_a_smooth_glass_sphere_vanishes_in_a_white_furnace(integrator):
    """Lossless glass under uniform light: every path ends on the sky, so every pixel is the sky's 1."""
    s = Scene()
    s.set_camera(position=[0, 0, 3], look_at=[0, 0, 0], fov=25)
    s.set_film(width=16, height=16, spp=128)
    s.add_material("glass", type="dielectric", ior=1.5, roughness=0.0)
    s.add_shape("sphere", center=[0, 0, 0], radius=0.5, material="glass", subdivisions=5)
    s.add_light("constant", radiance=[1, 1, 1])
    got, se = mean_and_se(rtsss.render(s, spp=128, integrator=integrator, seed=5, max_depth=64))
    assert np.all(np.abs(got - 1.0) < 4 * se + 1e-4), (got, se)


def test_rough_glass_loses_only_what_single_scattering_microfacets_lose():
    """A rough interface (GGX without multiple scattering between microfacets, as pbrt-v4's and Mitsuba 3's) keeps
    no more than the light, and the rougher loses more."""
    means = []
    for roughness in (0.2, 0.6):
        s = Scene()
        s.set_camera(position=[0, 0, 3], look_at=[0, 0, 0], fov=25)
        s.set_film(width=16, height=16, spp=64)
        s.add_material("glass", type="dielectric", ior=1.5, roughness=roughness)
        s.add_shape("sphere", center=[0, 0, 0], radius=0.5, material="glass", subdivisions=5)
        s.add_light("constant", radiance=[1, 1, 1])
        got, se = mean_and_se(rtsss.render(s, spp=64, integrator="path", seed=7, max_depth=64))
        assert np.all(got < 1.0 + 4 * se) and np.all(got > 0.75), (roughness, got)
        means.append(got[0])
    assert means[1] < means[0]


@pytest.mark.parametrize("key,value,message", [
    ("attenuation_color", [0.5, 0.0, 0.5], r"materials\.glass\.attenuation_color"),
    ("attenuation_color", [1.2, 0.5, 0.5], r"materials\.glass\.attenuation_color"),
    ("attenuation_distance", -1.0, r"materials\.glass\.attenuation_distance"),
    ("ior", 0.5, r"materials\.glass\.ior"),
    ("color", [1, 1, 1], r"materials\.glass.*color"),
])
def test_bad_dielectric_fields_are_named(key, value, message):
    s = Scene()
    with pytest.raises((SceneError, ValueError), match=message):
        s.add_material("glass", type="dielectric", **{key: value})
