"""The closed-volume rule of subsurface materials (docs/scene.md, "Subsurface materials need closed
meshes"), as a part of rtsss.scene.Scene: which objects can hold a medium, which media the ray tracer can
resolve there, and the diffuse stand-ins of those that cannot."""

from __future__ import annotations

import numpy as np

from ..options import RAY_EPSILON_SCALE
from .geometry import closure, mean_free_path_note, signed_volume

# VolumeChecks._unresolved_media: the mean free path below which, in ray offsets, a medium renders diffuse
UNRESOLVED_MFP = 0.2


class VolumeChecks:
    """Scene's volume checks (Scene provides shapes, materials, object_ids(), _checked and _warn)."""

    def check_volumes(self):
        """Applies the closed-volume rule: the subsurface shapes of each object
        (one shape, or all shapes sharing an ``object`` name) must together
        form a closed surface, or they cannot hold a volume. Those of an open
        object fall back to a diffuse material of their transmission colour,
        with one warning per object. Called when a scene is read, when an
        unnamed shape is added and by ``to_core()``; objects already checked
        in their present form are skipped."""
        groups: dict[int, list] = {}
        for mesh, oid in zip(self.shapes, self.object_ids()):
            groups.setdefault(oid, []).append(mesh)
        for members in groups.values():
            key = tuple(id(m) for m in members)
            if key in self._checked:
                continue
            self._checked.add(key)
            volume = [m for m in members if self.materials[m.material]["type"] == "subsurface"]
            if volume:
                self._check_volume(volume)

    def _check_volume(self, meshes: list):
        """The closed-volume rule for the subsurface shapes of one object."""
        offsets = np.cumsum([0] + [m.num_vertices for m in meshes[:-1]])
        positions = np.concatenate([m.positions for m in meshes])
        indices = np.concatenate([m.indices + o for m, o in zip(meshes, offsets)])
        boundary, nonmanifold = closure(positions, indices)
        names = ", ".join(dict.fromkeys(repr(m.material) for m in meshes))
        who = ", ".join(m.label for m in meshes)
        if len(meshes) > 1:
            who += f" (object {meshes[0].object!r})"
        if boundary == 0 and nonmanifold == 0:
            self._unresolved_media(meshes, positions, who)
            media = list(dict.fromkeys(m.material for m in meshes
                                       if self.materials[m.material]["type"] == "subsurface"))
            if not media:   # (every one too dense: rendered diffuse)
                return
            if signed_volume(positions, indices) < 0:
                self._warn(f"{who}: the faces of this closed mesh point inward (negative volume), "
                           f"so subsurface material {', '.join(map(repr, media))} sees it inside out")
            for name in media:   # units: the medium against the object
                note = mean_free_path_note(self.materials[name], positions)
                if note:
                    self._warn(f"{who}: subsurface material {name!r}: {note}")
            return
        for m in meshes:
            m.material = self._fallback_material(m.material)
        what = f"{boundary} boundary edges" + (f", {nonmanifold} non-manifold edges" if nonmanifold else "")
        self._warn(f"{who}: the mesh is not closed ({what}), so it cannot hold the volume of subsurface "
                   f"material {names}; rendering it with a diffuse material of its transmission_color")

    def _unresolved_media(self, meshes: list, positions: np.ndarray, who: str):
        """Media too dense for the ray tracer to resolve at the object: a mean free path (every channel) under
        UNRESOLVED_MFP of the ray offset there (src/render/tracer.h's ray_epsilon, RAY_EPSILON_SCALE (1 + |p|)),
        where probes and walks start past the light's whole path. Such a medium looks like a diffuse surface of
        its transmission_color (the colour's meaning), which its shapes are then rendered as, with a warning (the
        object's other media keep their checks). Measured (tenth session, a unit sphere, offset 2e-5): both
        integrators within 2% of that diffuse surface down to a mean free path of 3e-6, the walk 4% dark at
        1e-6, both 10-26% dark at 1e-7, black by 1e-9."""
        offset = RAY_EPSILON_SCALE * (1.0 + float(np.max(np.abs(positions))))
        dense = [name for name in dict.fromkeys(m.material for m in meshes)
                 if self.materials[name]["scale"] * max(self.materials[name]["scattering_color"])
                 < UNRESOLVED_MFP * offset]
        if not dense:
            return
        for m in meshes:
            if m.material in dense:
                m.material = self._fallback_material(m.material)
        self._warn(f"{who}: subsurface material(s) {', '.join(map(repr, dense))}: the mean free path (scale x "
                   f"scattering_color) is under {UNRESOLVED_MFP:g} of the ray offset at this object "
                   f"({offset:.3g} scene units), too dense for the ray tracer to resolve; rendering it with a "
                   f"diffuse material of its transmission_color, which a medium this dense looks like")

    def _fallback_material(self, name: str) -> str:
        """The diffuse stand-in of subsurface material `name` (created once)."""
        fallback = f"{name} (diffuse fallback)"
        if fallback not in self.materials:
            m = self.materials[name]
            self.materials[fallback] = {"type": "diffuse", "color": m["transmission_color"],
                                        "texture": m["transmission_texture"]}
        return fallback

