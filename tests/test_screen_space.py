"""Screen-space diffusion (diffusion_lookup = screen | hybrid; src/render/screen_space.h): the screen's
answers estimate the same profile integral as the probe rays wherever the camera sees the surface, the
lookups it must reject are rejected, `hybrid` traces what `screen` loses, and bad values are refused.
Thresholds are the comparisons' own standard errors (independent seeds)."""

import warnings
from pathlib import Path

import numpy as np
import pytest

import rtsss
from rtsss.scene import Scene

SKIN = {"type": "subsurface", "transmission_color": [0.85, 0.55, 0.45], "scattering_color": [1.0, 0.35, 0.2],
        "scale": 0.02}
PROFILE_ONLY = dict(specular=False, transmission=False, single_scattering=False, max_depth=0)


def box(lo, hi):
    """An axis-aligned box mesh (outward winding) from corner lo to corner hi."""
    import trimesh
    b = trimesh.creation.box(bounds=[lo, hi])
    return {"type": "mesh", "positions": b.vertices.tolist(), "indices": b.faces.tolist()}


def scene(shapes, lights, size=64, camera=None, skin=SKIN):
    d = {"camera": camera or {"position": [0, 0.6, 1.0], "look_at": [0, 0, 0], "fov": 40},
         "film": {"width": size, "height": size, "spp": 4},
         "integrator": {"type": "rtsss"},
         "materials": {"skin": skin, "grey": {"type": "diffuse", "color": 0.5}},
         "shapes": shapes, "lights": lights}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (open meshes, scale checks: not what these tests are about)
        return Scene.from_dict(d)


def slab(thickness=1.0):
    return dict(box([-4, -thickness, -4], [4, 0, 4]), material="skin")


SUN = [{"type": "directional", "direction": [0.2, -1, 0.1], "irradiance": 1.0}]


# Each lookup renders its own seeds, so that the comparisons of one lookup with another are independent (with the
# same seeds, trace and a lookup drew the same camera rays: correlated, and z below overstated the noise).
SEED_BASE = {"trace": 7000, "screen": 17000, "hybrid": 27000}


def seed_means(sc, seeds, region, layer="diffusion", spp=16, **opts):
    """Per seed, the mean of `layer` over the pixels region (a numpy index), per channel."""
    out = []
    base = SEED_BASE[opts.get("diffusion_lookup", "trace")]
    for s in range(seeds):
        r = rtsss.render(sc, spp=spp, seed=base + 13 * s, **opts)
        out.append(r.aovs[layer][region].reshape(-1, 3).mean(0))
    return np.array(out)


def z(a, b):
    """Per channel: (mean a - mean b) over its standard error."""
    se = np.sqrt(a.var(0, ddof=1) / len(a) + b.var(0, ddof=1) / len(b))
    return (a.mean(0) - b.mean(0)) / se


INTERIOR = np.s_[20:44, 20:44]  # far from the image border: every disk sample lands on the screen


@pytest.mark.parametrize("kernel", ["camera_facing", "normal"])
def test_screen_answers_the_profile_integral_on_a_visible_slab(kernel):
    sc = scene([slab()], SUN)
    trace = seed_means(sc, 6, INTERIOR, probe_kernel="normal", **PROFILE_ONLY)
    for lookup in ("screen", "hybrid"):
        got = seed_means(sc, 6, INTERIOR, diffusion_lookup=lookup, screen_kernel=kernel, **PROFILE_ONLY)
        assert np.all(np.abs(z(got, trace)) < 4.5), (lookup, kernel, got.mean(0) / trace.mean(0))


def test_every_camera_visible_subsurface_pixel_looks_up_every_disk_sample():
    sc = scene([slab()], SUN, size=32, camera={"position": [0, 1.0, 0.01], "look_at": [0, 0, 0], "fov": 30})
    r = rtsss.render(sc, spp=3, probe_samples=5, diffusion_lookup="screen", **PROFILE_ONLY)
    assert r.stats["screen_lookups"] == 32 * 32 * 3 * 5
    # Looking straight down on the slab: only samples projecting off the screen are rejected, few of them.
    assert 0 < r.stats["screen_fallback_fraction"] < 0.2
    assert "screen_lookups" not in rtsss.render(sc, spp=1, **PROFILE_ONLY).stats  # trace: none


def test_an_occluder_is_rejected_and_hybrid_traces_what_screen_loses():
    # A diffuse bar just above the slab hides a strip of it from the camera: disk samples of the pixels
    # beside the strip that project onto the bar are rejected (another object).
    bar = dict(box([-0.02, 0.0, -4], [0.02, 0.03, 4]), material="grey")
    sc = scene([slab(), bar], [{"type": "directional", "direction": [0, -1, 0], "irradiance": 1.0}],
               camera={"position": [0.0, 1.0, 0.01], "look_at": [0, 0, 0], "fov": 12})
    r = rtsss.render(sc, spp=1, diffusion_lookup="screen", **PROFILE_ONLY)
    d = r.aovs["depth"][..., 0]
    beside = np.zeros(d.shape, bool)
    beside[20:44, :] = True
    beside &= d > np.median(d) - 1e-3  # slab pixels, not the bar's
    cols = np.where(beside.any(0))[0]
    near = np.zeros_like(beside)
    bar_cols = np.where((d < np.median(d) - 1e-3).any(0))[0]
    for c in (bar_cols.min() - 3, bar_cols.min() - 2, bar_cols.max() + 2, bar_cols.max() + 3):
        near[:, c] = beside[:, c]
    assert near.sum() > 20 and cols.size > 0
    trace = seed_means(sc, 6, near, probe_kernel="normal", **PROFILE_ONLY)
    screen = seed_means(sc, 6, near, diffusion_lookup="screen", **PROFILE_ONLY)
    hybrid = seed_means(sc, 6, near, diffusion_lookup="hybrid", **PROFILE_ONLY)
    # The occluded light is lost: in red, whose profile reaches under the bar from 2-3 pixels away.
    assert z(screen, trace)[0] < -5, screen.mean(0) / trace.mean(0)
    assert np.all(np.abs(z(hybrid, trace)) < 4.5), hybrid.mean(0) / trace.mean(0)


@pytest.mark.parametrize("thickness, radius, spread, interface", [
    (0.004, 0.0, True, "diffuse"), (0.012, 0.0, True, "diffuse"), (0.012, 0.016, True, "diffuse"),
    (0.012, 0.016, False, "diffuse"), (0.004, 0.0, True, "dielectric"), (0.012, 0.0, True, "dielectric")])
def test_the_far_side_of_a_thin_part_hybrid_traces_and_screen_probes_once(thickness, radius, spread,
                                                                                  interface):
    # A sheet lit from behind: its diffusion comes through the far side (the thin-slab correction's kappa_T),
    # which the screen cannot see. hybrid traces it for every disk sample; screen with one far probe a shading
    # point (screen_far_probe), drawn from this flat face's own weights, so exact for it in the drawn channel.
    # With the probe ball's radius (max_radius) near the thickness, the ball holds only part of the far face's
    # spread, or without thin_slab_spread of the profile. Behind the
    # dielectric interface the far side's light takes the far side's view weight (w_far, not the near side's, which
    # read 0.7-2 % more: 12 seeds of 32 spp put that at z 5-9).
    sheet = dict(box([-4, -thickness, -4], [4, 0, 4]), material="skin")
    sc = scene([sheet], [{"type": "directional", "direction": [0, 1, 0], "irradiance": 1.0}])
    opts = dict(PROFILE_ONLY, max_radius=radius, thin_slab_spread=spread, interface=interface)
    n, spp = (12, 32) if interface == "dielectric" else (6, 16)
    trace = seed_means(sc, n, INTERIOR, spp=spp, probe_kernel="normal", **opts)
    assert trace.mean() > 0
    for lookup in ("hybrid", "screen"):
        got = seed_means(sc, n, INTERIOR, spp=spp, diffusion_lookup=lookup, **opts)
        assert np.all(np.abs(z(got, trace)) < 4.5), (lookup, got.mean(0) / trace.mean(0))


def rod(radius, length=8.0):
    """A round rod of skin of `radius` along x, its top along y = 0 (96 sections)."""
    import trimesh
    m = trimesh.creation.cylinder(radius=radius, height=length, sections=96)
    m.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    m.apply_translation([0, -radius, 0])
    return {"type": "mesh", "positions": m.vertices.tolist(), "indices": m.faces.tolist(), "material": "skin"}


@pytest.mark.parametrize("radius, spread", [(0.001, True), (0.004, True), (0.002, False)])
def test_screen_finds_a_backlit_rods_far_face_as_trace_does(radius, spread):
    # A rod of skin (mean free path 4 / 1.4 / 0.8 mm) seen from above and lit from below only, so that its top's
    # diffusion is all far side. Its far face is as narrow as the rod and deepest at its middle: screen's far
    # probe meets it where it is. The one far point it replaced, weighted with a flat face's whole weight, read
    # 3.4 / 1.8 / 1.4x trace at 1 mm and 1.6 / 1.1 / 0.75x at 4 mm (bench/screen_thin_parts.py). Mutation checks:
    # the far probe's density per unit area without the |n_q . n| of a tilted hit read 0.71-0.92x, and red's
    # density in place of the channels' mixture 1.10-2.40x (and failed the sheet's test, 1.2-3.9x in green and
    # blue).
    half = 4.0 * radius
    sc = scene([rod(radius)], [{"type": "directional", "direction": [0, 1, 0], "irradiance": 1.0}], size=48,
               camera={"position": [0, 0.5, 1e-4], "look_at": [0, 0, 0],
                       "fov": float(np.degrees(2 * np.arctan(half / 0.5)))}, skin=dict(SKIN, scale=0.004))
    region = np.s_[22:26, 12:36]  # the rod's top, a third of its radius either side of the crest
    opts = dict(PROFILE_ONLY, thin_slab_spread=spread)
    trace = seed_means(sc, 6, region, probe_kernel="normal", **opts)
    got = seed_means(sc, 6, region, diffusion_lookup="screen", **opts)
    assert np.all(np.abs(z(got, trace)) < 4.5), (radius, spread, got.mean(0) / trace.mean(0))


def roof(**kw):
    """open_book upside down: two thin plates meeting at a ridge along x, their outer faces facing each other's
    across it from below the other's tangent plane (far-facing: n_A . n_B = -cos(2 half_angle))."""
    import trimesh
    b = open_book(**kw)
    m = trimesh.Trimesh(np.array(b["positions"]) * [1, -1, 1], np.array(b["indices"])[:, ::-1], process=True)
    assert m.is_watertight and m.is_winding_consistent and m.volume > 0
    return {"type": "mesh", "positions": m.vertices.tolist(), "indices": m.faces.tolist(), "material": "skin"}


@pytest.mark.parametrize("spread", [False, True])
def test_screen_takes_a_far_facing_plate_below_the_tangent_plane_once(spread):
    # A steep roof of skin 4 mm thick (plates 60 degrees from level), lit and seen from above: beside the ridge,
    # the other plate's outer face is in view, far-facing and below the shading point's tangent plane, where
    # trace's probes weight it as a far-side hit. screen's far probe, starting in that plane, meets it too, so
    # the screen's own texel of it must not count again: without that exclusion screen read 1.8 / 1.7 / 1.6x
    # trace without thin_slab_spread (mutation check; z 12-49). Against trace's default three-axis probes (the
    # normal axis alone reads the same within 1-2 standard errors here).
    sc = scene([roof()], [{"type": "directional", "direction": [0, -1, 0], "irradiance": 1.0}],
               camera={"position": [0, 0.10, 0.0001], "look_at": [0, -0.02, 0], "fov": 40})
    region = np.s_[26:34, 16:48]  # one plate, beside the ridge
    opts = dict(PROFILE_ONLY, thin_slab_spread=spread, gap_detour=False)
    trace = seed_means(sc, 8, region, probe_kernel="three_axis", **opts)
    got = seed_means(sc, 8, region, diffusion_lookup="screen", **opts)
    assert np.all(np.abs(z(got, trace)) < 4.5), (spread, got.mean(0) / trace.mean(0))


def open_book(t=0.004, arm=0.04, half_angle=np.radians(30), half_x=0.05):
    """Two thin plates (thickness t, arms `arm` long) meeting at a fold along x, opening upwards at 2 half_angle:
    each page's inner face faces the other's (a fold facing the shading point, above its tangent plane)."""
    import trimesh
    s, c = np.sin(half_angle), np.cos(half_angle)
    P1, P2 = arm * np.array([s, c]), arm * np.array([-s, c])
    poly = [np.array([0.0, -t / s]), P1 + t * np.array([c, -s]), P1, np.zeros(2), P2, P2 + t * np.array([-c, -s])]
    V = np.array([[x, y, zz] for x in (-half_x, half_x) for zz, y in poly])
    n = len(poly)
    sides = [f for i in range(n) for f in ([i, (i + 1) % n, n + (i + 1) % n], [i, n + (i + 1) % n, n + i])]
    caps = [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]]
    for flip in (False, True):
        c0 = [f[::-1] for f in caps] if flip else caps
        m = trimesh.Trimesh(V, np.array(sides + c0 + [[n + f[0], n + f[2], n + f[1]] for f in c0]), process=True)
        if m.is_winding_consistent:
            break
    if m.volume < 0:
        m.invert()
    assert m.is_watertight and m.is_winding_consistent
    return {"type": "mesh", "positions": m.vertices.tolist(), "indices": m.faces.tolist(), "material": "skin"}


@pytest.mark.parametrize("spread", [False, True])
def test_screen_keeps_a_fold_above_the_tangent_plane_of_a_thin_part(spread):
    # An open book of skin 4 mm thick, lit and seen from above: a page's far face is the screen's far point, and
    # the other page's inner face faces it from above its tangent plane. Without thin_slab_spread a probe hit
    # there is weighted as a far-side hit (kappa_T R), so screen must count that texel too (it did not: 0.38-0.42x
    # of trace, all of the other page lost); with the spread its weight is 0 either way. The reference is trace
    # with its default three-axis probes: normal-axis probes read 4-5 % less red here (z 3.9-6.5 at 12-24 seeds),
    # since they cannot find the page's lit rim, a face along the normal (three-axis probes, hybrid and hybrid's
    # normal disk, which sees it down the camera rays, agree). The allowance of 10 % is screen's own error at this
    # crease, measured at 12 seeds: -7.3 / -2.0 / -0.5 % with the spread (a case the fix leaves bit-identical),
    # -6.7 / -3.2 / -3.2 % without.
    sc = scene([open_book()], [{"type": "directional", "direction": [0, -1, 0], "irradiance": 1.0}],
               camera={"position": [0, 0.12, 0.0001], "look_at": [0, 0.02, 0], "fov": 40})
    region = np.s_[24:40, 36:52]  # one page, beside the crease
    opts = dict(PROFILE_ONLY, thin_slab_spread=spread, gap_detour=False)
    trace = seed_means(sc, 6, region, probe_kernel="three_axis", **opts)
    got = seed_means(sc, 6, region, diffusion_lookup="screen", **opts)
    se = np.sqrt(got.var(0, ddof=1) / len(got) + trace.var(0, ddof=1) / len(trace))
    diff = np.abs(got.mean(0) - trace.mean(0))
    assert np.all(diff <= 4.5 * se + 0.10 * trace.mean(0)), (spread, got.mean(0) / trace.mean(0))


def test_screen_lookups_in_the_full_integrator_keep_the_image_close():
    # The whole integrator (specular, transmission, single scattering, bounces) around the lookup, on a
    # sphere: the image the same within noise wherever the sphere is not near its silhouette.
    sc = scene([{"type": "sphere", "center": [0, 0, 0], "radius": 0.25, "material": "skin", "subdivisions": 5}],
               SUN, camera={"position": [0, 0, 1.0], "look_at": [0, 0, 0], "fov": 36})
    centre = np.s_[24:40, 24:40]
    trace = seed_means(sc, 6, centre, layer="color", probe_kernel="camera_facing")
    hybrid = seed_means(sc, 6, centre, layer="color", diffusion_lookup="hybrid")
    assert np.all(np.abs(z(hybrid, trace)) < 4.5), hybrid.mean(0) / trace.mean(0)


@pytest.mark.parametrize("opts, message", [
    ({"diffusion_lookup": "gbuffer"}, "diffusion_lookup = 'gbuffer' is not one of 'trace', 'screen', 'hybrid'"),
    ({"screen_kernel": "three_axis"}, "screen_kernel = 'three_axis' is not one of 'camera_facing', 'normal'"),
    ({"diffusion_lookup": "screen", "rtxcr": True}, "diffusion_lookup = 'screen' and the rtxcr_\\* study"),
])
def test_bad_lookup_options_are_one_clear_error(opts, message):
    sc = scene([slab()], SUN, size=8)
    with pytest.raises(ValueError, match=message):
        rtsss.render(sc, spp=1, **opts)


def test_the_traced_share_counts_every_chord_hybrid_traces():
    """Found in review: screen_fallback_fraction was hybrid's only count, yet with the thin-slab correction it
    also traces the camera chord of accepted samples on thin parts (a backlit shell: 9% rejected, nearly
    trace's time). screen_traced counts both: hybrid's rejected samples without the correction, every
    sample here with it (every visible pixel of the shell is thin), none for screen."""
    s = rtsss.load_scene(str(Path(__file__).resolve().parents[1] / "examples" / "backlit.json"))
    s.set_film(24, 24, 2)
    stats = {(lk, ts): rtsss.render(s, diffusion_lookup=lk, thin_slab=ts).stats
             for lk in ("screen", "hybrid") for ts in (True, False)}
    for ts in (True, False):
        assert stats["screen", ts]["screen_traced"] == 0
    assert stats["hybrid", False]["screen_traced"] == stats["hybrid", False]["screen_fallbacks"] > 0
    on = stats["hybrid", True]
    assert on["screen_traced"] > on["screen_fallbacks"] and on["screen_traced_fraction"] > 0.5, on
