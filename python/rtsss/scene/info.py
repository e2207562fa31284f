"""``Scene.info()``: the human-readable summary of a scene (``rtsss info SCENE``)."""

from __future__ import annotations

from collections import Counter


def _vec(v) -> str:
    """A vector for info(): (1, 2.5, 3)."""
    return "(" + ", ".join(f"{float(x):.4g}" for x in v) + ")"


def info_lines(scene) -> list[str]:
    """The lines of Scene.info()."""
    tris = sum(s.num_triangles for s in scene.shapes)
    verts = sum(s.num_vertices for s in scene.shapes)
    lines = [f"scene: {scene.source or '(built in Python)'}",
             f"triangles: {tris:,} in {len(scene.shapes)} shape{'s' if len(scene.shapes) != 1 else ''}, "
             f"vertices: {verts:,}"]
    for s, oid in zip(scene.shapes, scene.object_ids()):
        extras = [f"emission {_vec(s.emission)}" + (" (two-sided)" if s.two_sided else "")] if s.is_emissive else []
        extras += [f"{s.dropped} degenerate dropped"] if s.dropped else []
        lines.append(f"  {s.label}: {s.kind}, {s.num_triangles:,} triangles, {s.num_vertices:,} vertices, "
                     f"material {s.material!r}, object {oid}{''.join(', ' + e for e in extras)}")
    by_type = Counter(light["type"] for light in scene.lights)
    emissive = sum(s.is_emissive for s in scene.shapes)
    parts = [f"{n} {t}" for t, n in by_type.items()] + ([f"{emissive} emissive mesh{'es' if emissive > 1 else ''}"]
                                                        if emissive else [])
    lines.append(f"lights: {len(scene.lights) + emissive}" + (f" ({', '.join(parts)})" if parts else ""))
    lines.append(f"materials: {len(scene.materials)}")
    for name, m in scene.materials.items():
        users = [s.label.split(" ")[0] for s in scene.shapes if s.material == name]
        lines.append(f"  {name}: {m['type']}, " + (f"used by {', '.join(users)}" if users else "unused"))
    if scene.shapes:
        lo, hi = scene.bounds()
        lines.append(f"bounds: {_vec(lo)} .. {_vec(hi)}")
    cam = scene.camera
    lines.append("camera: automatic (frames the bounds)" if cam is None else
                 f"camera: position {_vec(cam['position'])}, look_at {_vec(cam['look_at'])}, "
                 f"up {_vec(cam['up'])}, fov {cam['fov']:.4g}")
    lines.append(f"film: {scene.width} x {scene.height}, {scene.spp} spp")
    opts = {k: v for k, v in scene.integrator_options.items() if k != "type"}
    lines.append(f"integrator: {scene.integrator_options.get('type', 'rtsss')}"
                 + (f" ({', '.join(f'{k}={v}' for k, v in opts.items())})" if opts else ""))
    lines += [f"warning: {w}" for w in scene.warnings]
    return lines
