"""Tests of scene geometry: closure warnings and fallbacks, transforms, primitives and inline meshes."""

import math
import warnings

import numpy as np
import pytest

from rtsss import scene as scene_module
from rtsss.scene import Scene, closure, signed_volume
from scene_util import BOX_INDICES, BOX_POSITIONS, base_dict, inline_mesh, load, mutated

trimesh = pytest.importorskip("trimesh")


# ===================================================================== warnings and fallbacks
def test_open_subsurface_mesh_warns_once_and_falls_back():
    d = mutated(("shapes[1].material", "skin"))   # the plane is open: 4 boundary edges
    with pytest.warns(RuntimeWarning) as record:
        s = Scene.from_dict(d)
    assert len(record) == 1
    message = str(record[0].message)
    assert message.startswith("shapes[1]: the mesh is not closed (4 boundary edges)") and "'skin'" in message
    assert s.warnings == [message]
    assert s.shapes[0].material == "skin"                      # the closed sphere keeps it
    fallback = s.materials[s.shapes[1].material]
    assert fallback["type"] == "diffuse" and fallback["color"] == s.materials["skin"]["transmission_color"]
    core = s.to_core()
    assert core["materials"][core["meshes"][1]["material"]]["type"] == "diffuse"
    assert core["materials"][core["meshes"][0]["material"]]["type"] == "subsurface"


def box_halves(**kw):
    """The box as two open shapes (6 triangles each) that close only together."""
    return [inline_mesh(indices=BOX_INDICES[:6], material="skin", **kw),
            inline_mesh(indices=BOX_INDICES[6:], material="skin", **kw)]


def test_shapes_of_one_object_close_together():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = Scene.from_dict(mutated(lambda d: d["shapes"].extend(box_halves(object="box"))))
    assert [m.material for m in s.shapes[2:]] == ["skin", "skin"]
    assert len({m["object"] for m in s.to_core()["meshes"][2:]}) == 1
    with pytest.warns(RuntimeWarning) as record:   # without the object name each half is open
        s = Scene.from_dict(mutated(lambda d: d["shapes"].extend(box_halves())))
    assert len(record) == 2 and all("not closed" in str(r.message) for r in record)
    assert [m.material for m in s.shapes[2:]] == ["skin (diffuse fallback)"] * 2


def test_builder_checks_named_objects_when_complete():
    s = Scene()
    s.add_material("skin", "subsurface")
    half, other = box_halves(object="box")
    s.add_mesh(half["positions"], half["indices"], "skin", object="box")   # open so far: no warning yet
    s.add_mesh(other["positions"], other["indices"], "skin", object="box")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s.to_core()
    s.add_mesh(half["positions"], half["indices"], "skin", object="lid")
    with pytest.warns(RuntimeWarning, match=r"^shapes\[2\] \(lid\): the mesh is not closed \(6 boundary edges\)"):
        core = s.to_core()
    assert [core["materials"][m["material"]]["type"] for m in core["meshes"]] == ["subsurface"] * 2 + ["diffuse"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # checked once
        s.to_core()


def test_inward_closed_subsurface_mesh_warns():
    with pytest.warns(RuntimeWarning, match=r"point inward \(negative volume\)"):
        Scene.from_dict(mutated(("shapes[1]", inline_mesh(indices=BOX_INDICES[:, ::-1], material="skin"))))


def test_no_lights_warns():
    with pytest.warns(RuntimeWarning, match=r"^lights: the scene has no lights"):
        Scene.from_dict(mutated(("lights", [])))
    with warnings.catch_warnings():   # an emissive mesh is a light
        warnings.simplefilter("error")
        Scene.from_dict(mutated(lambda d: (d.update(lights=[]), d["shapes"][1].update(emission=[5, 5, 5]))))


def test_degenerate_triangles_are_dropped_silently():
    positions = np.vstack([BOX_POSITIONS, [[0.5, 0.5, 0.5]]])      # vertex 8 repeats vertex 7
    indices = np.vstack([BOX_INDICES, [[0, 0, 1], [7, 8, 6]]])      # a repeated index, a zero-area triangle
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = Scene.from_dict(mutated(("shapes[1]", inline_mesh(positions=positions, indices=indices, material="skin"))))
    mesh = s.shapes[1]
    assert mesh.num_triangles == 12 and mesh.dropped == 2 and mesh.num_vertices == 8
    assert s.materials[mesh.material]["type"] == "subsurface"


# ===================================================================== transforms
def box(**transform):
    s = load(mutated(("shapes[1]", inline_mesh(transform=transform or None))))
    return s.shapes[1]


def test_translate_rotate_scale_place_a_box():
    m = box(scale=[2, 1, 1], rotate=[0, 90, 0], translate=[1, 2, 3])
    lo, hi = m.positions.min(axis=0), m.positions.max(axis=0)
    # scale x by 2, then rotate +90 degrees about Y (x -> -z), then translate
    np.testing.assert_allclose(lo, [0.5, 1.5, 2.0], atol=1e-6)
    np.testing.assert_allclose(hi, [1.5, 2.5, 4.0], atol=1e-6)
    i = np.argmin(np.linalg.norm(m.positions - [1.5, 2.5, 2.0], axis=1))   # image of (0.5, 0.5, 0.5)
    np.testing.assert_allclose(m.positions[i], [1.5, 2.5, 2.0], atol=1e-6)
    assert signed_volume(m.positions, m.indices) == pytest.approx(2.0, rel=1e-6)


def test_euler_order_is_x_then_y_then_z():
    m = load(mutated(("shapes[1]", inline_mesh(positions=[[0, 1, 0], [1, 0, 0], [0, 0, 1]], indices=[[0, 1, 2]],
                                               transform={"rotate": [90, 90, 0]})))).shapes[1]
    # X first: (0,1,0) -> (0,0,1); then Y: (0,0,1) -> (1,0,0). (Y first would give (0,0,1).)
    np.testing.assert_allclose(m.positions[0], [1, 0, 0], atol=1e-6)


def test_matrix_equals_trs():
    trs = dict(scale=[1, 2, 3], rotate=[10, 20, 30], translate=[-1, 0.5, 2])
    matrix = scene_module._compose(np.array(trs["translate"]), np.array(trs["rotate"]), np.array(trs["scale"]))
    np.testing.assert_allclose(box(matrix=matrix.tolist()).positions, box(**trs).positions, atol=1e-6)
    s = Scene()
    s.add_material("m", "diffuse")
    np.testing.assert_allclose(s.add_mesh(BOX_POSITIONS, BOX_INDICES, "m", transform=matrix).positions,
                               box(**trs).positions, atol=1e-6)


def face_normals(m):
    p = m.positions.astype(np.float64)[m.indices]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def test_normals_transform_by_inverse_transpose():
    d = mutated(("shapes[0].transform", {"scale": [1, 2, 3], "rotate": [0, 0, 30]}))
    d["shapes"][0].update(center=[0, 0, 0], radius=1.0)
    m = load(d).shapes[0]
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1, atol=1e-6)
    # an ellipsoid's normal: inverse-transposed sphere normal, = A^-T p for the unit-sphere point p
    a = scene_module._rotation([0, 0, 30]) @ np.diag([1, 2, 3])
    sphere_points = m.positions @ np.linalg.inv(a).T
    expected = sphere_points @ np.linalg.inv(a)
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    np.testing.assert_allclose(m.normals, expected, atol=1e-5)
    assert np.all(np.einsum("ij,ij->i", m.normals, m.positions) > 0)   # outward


@pytest.mark.parametrize("scale", [[-1, 1, 1], [1, -2, 1], [-1, -1, -1], -0.5])
def test_negative_scale_keeps_outward_winding(scale):
    d = mutated(("shapes[0].transform", {"scale": scale, "translate": [3, 0, 0]}))
    m = load(d).shapes[0]
    assert signed_volume(m.positions, m.indices) > 0
    # shading normals agree with the winding's geometric normals
    vertex_normal = m.normals[m.indices].mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", face_normals(m), vertex_normal) > 0.9)


# ===================================================================== primitives
@pytest.mark.parametrize("subdivisions", [0, 1, 3, 4])
def test_icosphere_is_closed_with_the_right_area(subdivisions):
    d = mutated(lambda d: d["shapes"][0].update(subdivisions=subdivisions, radius=2.0, center=[1, 2, 3]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # closed: no fallback warning
        m = Scene.from_dict(d).shapes[0]
    assert m.num_triangles == 20 * 4 ** subdivisions
    t = trimesh.Trimesh(m.positions, m.indices, process=False)
    t.merge_vertices(merge_tex=True, merge_norm=True)
    assert t.is_watertight and t.is_winding_consistent and t.volume > 0
    assert closure(m.positions, m.indices) == (0, 0)
    if subdivisions >= 3:
        assert t.area == pytest.approx(4 * math.pi * 2.0 ** 2, rel=1e-2)
    np.testing.assert_allclose(np.linalg.norm(m.positions - [1, 2, 3], axis=1), 2.0, rtol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0, atol=1e-6)
    np.testing.assert_allclose(m.normals, (m.positions - [1, 2, 3]) / 2.0, atol=1e-6)
    assert m.uvs.shape == (m.num_vertices, 2) and m.uvs.min() >= 0 and m.uvs.max() <= 1.5
    if subdivisions >= 2:   # no triangle's UVs straddle the seam (the bare icosahedron's faces are too wide)
        tri_u = m.uvs[m.indices, 0]
        assert np.all(tri_u.max(axis=1) - tri_u.min(axis=1) < 0.25)


def test_plane_faces_up_then_transform():
    s = load(base_dict())
    plane = s.shapes[1]
    assert plane.num_triangles == 2
    np.testing.assert_allclose(face_normals(plane), [[0, 1, 0]] * 2, atol=1e-6)
    np.testing.assert_allclose(plane.normals, [[0, 1, 0]] * 4)
    np.testing.assert_allclose(plane.positions.min(axis=0), [-2, 0, -2])
    np.testing.assert_allclose(plane.positions.max(axis=0), [2, 0, 2])
    d = mutated(("shapes[1].transform", {"rotate": [90, 0, 0], "translate": [0, 0, -1]}))   # a wall facing +Z
    wall = load(d).shapes[1]
    np.testing.assert_allclose(face_normals(wall), [[0, 0, 1]] * 2, atol=1e-6)
    np.testing.assert_allclose(wall.normals, [[0, 0, 1]] * 4, atol=1e-6)
    np.testing.assert_allclose(wall.positions[:, 2], -1, atol=1e-6)


# ===================================================================== inline arrays and the builder
def test_inline_arrays_lists_numpy_and_flat_indices():
    for positions, indices in [(BOX_POSITIONS, BOX_INDICES.tolist()),
                               (np.array(BOX_POSITIONS, dtype=np.float32), BOX_INDICES.astype(np.uint32)),
                               (np.array(BOX_POSITIONS), BOX_INDICES.reshape(-1))]:
        m = load(mutated(("shapes[1]", inline_mesh(positions=positions, indices=indices)))).shapes[1]
        assert m.num_triangles == 12 and m.num_vertices == 8
        assert m.positions.dtype == np.float32 and m.indices.dtype == np.int32


def test_inline_normals_are_normalised_and_uvs_kept():
    normals = np.array(BOX_POSITIONS) * 3
    uvs = np.random.default_rng(1).random((8, 2))
    m = load(mutated(("shapes[1]", inline_mesh(normals=normals, uvs=uvs)))).shapes[1]
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1, atol=1e-6)
    np.testing.assert_allclose(m.uvs, uvs, atol=1e-6)


def test_builder_scene_frames_the_camera_and_renders_to_core():
    s = Scene()
    s.add_material("skin", "subsurface", transmission_color=[0.8, 0.5, 0.4], scale=0.02)
    s.add_mesh(BOX_POSITIONS, BOX_INDICES, "skin", transform={"translate": [0, 0.5, 0]})
    s.add_shape("sphere", center=(2, 0, 0), radius=0.5, material="skin", subdivisions=1)
    s.add_light("point", position=(0, 3, 0), intensity=10)
    s.set_film(32, 16, 2)
    s.set_integrator("path", max_depth=3)
    assert s.camera is None
    core = s.to_core()
    cam = core["camera"]
    lo, hi = s.bounds()
    np.testing.assert_allclose(cam["look_at"], (lo + hi) / 2, atol=1e-6)
    assert cam["position"][2] > hi[2] and (cam["width"], cam["height"]) == (32, 16)
    assert s.integrator_options == {"type": "path", "max_depth": 3} and s.spp == 2
    assert len(core["meshes"]) == 2 and core["lights"][0]["type"] == "point"


def test_frame_fits_the_bounding_sphere():
    s = load(base_dict())
    cam = s.frame(fov=40)
    lo, hi = s.bounds()
    radius = np.linalg.norm(hi - lo) / 2
    distance = np.linalg.norm(np.subtract(cam["position"], cam["look_at"]))
    assert math.degrees(math.asin(radius / distance)) == pytest.approx(20.0)
    np.testing.assert_allclose(np.subtract(cam["position"], cam["look_at"]), [0, 0, distance])


def test_scene_without_camera_is_framed():
    s = load(mutated(lambda d: d.pop("camera")))
    assert s.camera is not None and s.camera["fov"] == 40


def test_inside_closed_mesh_is_the_sphere_test(rng):
    """The parity test against the analytic inside of a finely tessellated unit sphere; points within 1%
    of the surface (where the tessellation and the sphere disagree) are left out."""
    import trimesh
    from rtsss.scene.geometry import inside_closed_mesh
    s = trimesh.creation.icosphere(5)
    pts = rng.uniform(-1.3, 1.3, (300, 3))
    r = np.linalg.norm(pts, axis=1)
    keep = np.abs(r - 1) > 0.01
    got = inside_closed_mesh(s.vertices, s.faces, pts[keep])
    assert np.array_equal(got, r[keep] < 1)


def test_lights_and_a_camera_inside_a_medium_are_named():
    """Found in review: a lamp inside wax, an emissive shape inside it, or a camera inside it rendered black
    with both integrators and no word. Each is now named; outside ones are not."""
    import rtsss
    s = Scene()
    s.add_material("wax", "subsurface", transmission_color=0.9, scattering_color=1, scale=0.1)
    s.add_material("lamp", "diffuse")
    s.add_shape("sphere", radius=1, material="wax")
    s.add_shape("sphere", radius=0.2, material="lamp", emission=5)
    s.add_light("point", position=(0, 0, 0), intensity=10)
    s.add_light("sphere", center=(0, 0.5, 0), radius=0.1, radiance=1)
    s.add_light("point", position=(0, 0, 3), intensity=10)
    s.set_camera((0, 0, 4), (0, 0, 0))
    s.set_film(4, 4, 1)
    for camera_inside in (False, True):
        if camera_inside:
            s.set_camera((0, 0, 0.5), (0, 0, -1))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            rtsss.render(s, integrator="randomwalk")
        said = [str(w.message) for w in caught if "is inside subsurface object shapes[0]" in str(w.message)]
        want = ["lights[0] (point)", "lights[1] (sphere)", "emissive mesh 1"] + (["the camera"] if camera_inside else [])
        assert sorted(x.split(" is inside")[0] for x in said) == sorted(want), said


@pytest.mark.parametrize("g,scale,warned", [(0.9, 0.1, True), (0.5, 0.5, True), (0.9, 0.01, False),
                                            (0.0, 1.0, False), (0.4, 0.6, False)])
def test_forward_scattering_wider_than_the_object_is_named(g, scale, warned):
    """Found in review: at anisotropy 0.9 and a transport mean free path of 1 on a unit sphere, rtsss came
    out 39% darker than the walk (docs/validation.md section 4) with no word: the units check compared only
    the mean free path itself with the object."""
    s = Scene()
    s.add_material("m", "subsurface", transmission_color=1.0, scattering_color=1.0, scale=scale, anisotropy=g)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        s.add_shape("sphere", radius=1, material="m")
    said = [str(w.message) for w in caught if "transport mean free path" in str(w.message)]
    assert bool(said) == warned, said


def test_a_medium_too_dense_to_resolve_is_its_diffuse_colour():
    """Found in review: a mean free path far below the ray offset rendered black (0.046 at scale 1e-9 on a unit
    sphere, 0 at 1e-12) with only the units note. It now renders as the diffuse surface of its
    transmission_color, image for image, named in a warning; a resolvable medium stays a medium."""
    import rtsss

    def sphere(kind, **material):
        s = Scene()
        s.add_material("m", kind, **material)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            s.add_shape("sphere", radius=1, material="m")
        s.add_light("constant", radiance=1)
        s.set_camera((0, 0, 4), (0, 0, 0))
        s.set_film(8, 8, 4)
        return s, [str(w.message) for w in caught if "too dense for the ray tracer" in str(w.message)]

    for scale, dense in ((1e-9, True), (1e-7, True), (1e-4, False)):
        s, said = sphere("subsurface", transmission_color=(0.8, 0.5, 0.3), scattering_color=1.0, scale=scale)
        assert bool(said) == dense and (s.shapes[0].material == "m (diffuse fallback)") == dense, said
        if scale == 1e-9:
            assert np.array_equal(rtsss.render(s).color, rtsss.render(sphere("diffuse", color=(0.8, 0.5, 0.3))[0]).color)


def test_a_dense_medium_leaves_its_objects_other_media_checked():
    """Found reviewing the dense-medium fallback: once one medium of an object fell back to diffuse, the
    object's other media skipped their checks (here: forward scattering wider than the object)."""
    s = Scene()
    s.add_material("dense", "subsurface", scale=1e-9)
    s.add_material("wide", "subsurface", scattering_color=1.0, scale=0.1, anisotropy=0.9)
    half, other = box_halves(object="box")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        s.add_mesh(half["positions"], half["indices"], "dense", object="box")
        s.add_mesh(other["positions"], other["indices"], "wide", object="box")
        s.check_volumes()
    said = [str(w.message) for w in caught]
    assert any("too dense for the ray tracer" in w for w in said), said
    assert any("'wide'" in w and "transport mean free path" in w for w in said), said
