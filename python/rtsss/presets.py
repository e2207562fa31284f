"""Named subsurface materials: ``{"type": "subsurface", "preset": "skin1"}`` in a scene, ``--material skin1`` on
the command line, ``rtsss presets`` to list them (docs/materials.md).

Two families:

* **Measured media** of Jensen, Marschner, Levoy and Hanrahan, "A Practical Model for Subsurface Light
  Transport" (SIGGRAPH 2001), Figure 5: the reduced scattering and absorption coefficients sigma_s' and
  sigma_a in 1/mm per RGB channel, relative index of refraction 1.3 (marble 1.5). They are reduced
  coefficients, so the medium is taken as isotropic (g = 0), as pbrt-v4 does with the same table. In rtsss's
  parameters: the mean free path 1/(sigma_s' + sigma_a) per channel (``scattering_color`` its shape,
  ``scale`` its largest channel, in metres), and ``transmission_color`` the colour a thick slab of the medium
  shows under its own interface, of that index and the preset's roughness 0.3 (the boundary-aware map,
  docs/theory.md §2: ``lib.albedo_map_color(sigma_s' / sigma_t, 0, ior, 0.3)``). Rendered with ``interface:
  dielectric`` (or the walk's ``rough_dielectric``) its single-scattering albedo is the measured one again;
  with the default diffuse interface the albedo is the one that shows the same colour without a dielectric
  boundary.
* **Artist materials**: chosen by eye for common subjects (three skin tones, jade, wax, soap, marble), written
  directly in rtsss's parameters. Their sources are the measured media they lean on, and their colours are the
  colours they show; they are starting points, not measurements.

Lengths are metres. A scene in other units gives ``"units"`` beside ``"preset"`` (``"mm"``, ``"cm"``, ``"m"``
or ``"in"``): the preset's mean free path is then converted to them. Keys given beside ``"preset"`` override
the preset's.
"""

from __future__ import annotations

import numpy as np

# name: (sigma_s' [1/mm], sigma_a [1/mm], relative ior); Jensen et al. 2001, Figure 5.
JENSEN_2001 = {
    "apple": ((2.29, 2.39, 1.97), (0.0030, 0.0034, 0.046), 1.3),
    "chicken1": ((0.15, 0.21, 0.38), (0.015, 0.077, 0.19), 1.3),
    "chicken2": ((0.19, 0.25, 0.32), (0.018, 0.088, 0.20), 1.3),
    "cream": ((7.38, 5.47, 3.15), (0.0002, 0.0028, 0.0163), 1.3),
    "ketchup": ((0.18, 0.07, 0.03), (0.061, 0.97, 1.45), 1.3),
    "marble": ((2.19, 2.62, 3.00), (0.0021, 0.0041, 0.0071), 1.5),
    "potato": ((0.68, 0.70, 0.55), (0.0024, 0.0090, 0.12), 1.3),
    "skimmilk": ((0.70, 1.22, 1.90), (0.0014, 0.0025, 0.0142), 1.3),
    "skin1": ((0.74, 0.88, 1.01), (0.032, 0.17, 0.48), 1.3),
    "skin2": ((1.09, 1.59, 1.79), (0.013, 0.070, 0.145), 1.3),
    "spectralon": ((11.6, 20.4, 14.9), (0.0, 0.0, 0.0), 1.3),
    "wholemilk": ((2.55, 3.21, 3.77), (0.0011, 0.0024, 0.014), 1.3),
}
JENSEN_SOURCE = "Jensen et al. 2001, 'A Practical Model for Subsurface Light Transport', Fig. 5 (measured)"

# name: (transmission_color, mean free path per channel [mm], anisotropy, roughness, ior, source)
ARTIST = {
    "skin_light": ((0.86, 0.64, 0.54), (3.7, 1.4, 0.7), 0.0, 0.45, 1.4,
                   "artist: fair skin; mean free paths = skin1's diffusion lengths, 3.7 / 1.4 / 0.7 mm"),
    "skin_medium": ((0.74, 0.50, 0.38), (3.2, 1.2, 0.6), 0.0, 0.45, 1.4,
                    "artist: medium skin; as skin_light, more melanin (darker green and blue)"),
    "skin_dark": ((0.46, 0.29, 0.21), (2.6, 0.9, 0.45), 0.0, 0.45, 1.4,
                  "artist: dark skin; as skin_light, much more melanin"),
    "jade": ((0.55, 0.85, 0.60), (3.0, 3.0, 3.0), 0.2, 0.25, 1.66,
             "artist: green nephrite jade, forward scattering; ior of nephrite (1.61-1.67)"),
    "wax": ((0.92, 0.85, 0.70), (5.0, 3.5, 2.0), 0.0, 0.35, 1.44,
            "artist: beeswax candle; ior of paraffin wax"),
    "soap": ((0.90, 0.92, 0.85), (8.0, 7.5, 7.0), 0.0, 0.3, 1.5,
             "artist: translucent glycerin soap"),
    "marble_white": ((0.93, 0.92, 0.90), (8.5, 5.6, 4.0), 0.0, 0.15, 1.5,
                     "artist: polished white marble; mean free paths = marble's diffusion lengths"),
}

UNITS = {"m": 1.0, "cm": 100.0, "mm": 1000.0, "in": 1.0 / 0.0254}


def material_from_coefficients(sigma_s, sigma_a, g: float = 0.0, ior: float = 1.0, roughness: float = 0.3) -> dict:
    """The rtsss subsurface material of a homogeneous medium given by its scattering and absorption coefficients
    per RGB channel, in 1 / scene unit (pbrt-v4's sigma_s, sigma_a times its scale), HG anisotropy g and
    relative index of refraction ior: mfp = 1 / (sigma_s + sigma_a), and transmission_color the colour a thick
    slab of the medium shows under its own interface of that index and GGX roughness (docs/materials.md; the
    colour map of docs/theory.md §2.3, which is how the renderer gets the albedo back). Reduced coefficients
    (sigma_s' = sigma_s (1 - g)) go in with g = 0."""
    from . import lib
    s, a = np.broadcast_to(np.asarray(sigma_s, float), 3), np.broadcast_to(np.asarray(sigma_a, float), 3)
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(a)) and np.all(s >= 0) and np.all(a >= 0)
            and np.all(s + a > 0)):
        raise ValueError(f"sigma_s = {s.tolist()}, sigma_a = {a.tolist()}: expected finite, >= 0, and "
                         "sigma_s + sigma_a > 0 in every channel")
    sigma_t = s + a
    if not (0.0 <= roughness <= 1.0):
        raise ValueError(f"roughness = {roughness!r}: expected a GGX roughness in [0, 1]")
    colour = np.clip(lib.albedo_map_color(s / sigma_t, float(g), float(ior), float(roughness)), 0.0, 1.0)
    return _material(colour, 1.0 / sigma_t, g, roughness, ior)


def _material(colour, mfp, g, roughness, ior, unit: float = 1.0) -> dict:
    """The scene-file material of a colour and a mean free path per channel (in units of `unit` scene units:
    scattering_color its shape, scale its largest channel)."""
    mfp = np.asarray(mfp, float)
    top = float(mfp.max())
    return {"type": "subsurface", "transmission_color": [round(float(c), 4) for c in colour],
            "scattering_color": [round(float(x / top), 4) for x in mfp], "scale": top * unit,
            "anisotropy": float(g), "roughness": float(roughness), "ior": float(ior)}


def _build() -> dict:
    out = {}
    for name, (s, a, ior) in JENSEN_2001.items():   # 1/mm -> 1/m
        out[name] = {"material": material_from_coefficients(np.multiply(s, 1e3), np.multiply(a, 1e3), 0.0, ior),
                     "source": JENSEN_SOURCE, "sigma_s_prime_per_mm": list(s), "sigma_a_per_mm": list(a)}
    for name, (colour, mfp, g, rough, ior, source) in ARTIST.items():
        out[name] = {"material": _material(colour, mfp, g, rough, ior, unit=1e-3), "source": source}   # mm -> m
    return out


_PRESETS: dict | None = None


def presets() -> dict:
    """Every preset: name -> {"material": the scene-file material (metres), "source": where it comes from, and
    for the measured media their coefficients}."""
    global _PRESETS
    if _PRESETS is None:
        _PRESETS = _build()
    return _PRESETS


def names() -> list:
    return list(presets())


def lookup(name, path: str = "preset") -> dict:
    """The preset's material dict (a copy); names are case-insensitive (pbrt writes "Skin1"). Raises ValueError
    naming the field, the value and the close names."""
    if not isinstance(name, str):
        raise ValueError(f"{path} = {name!r}: expected a preset name (rtsss presets lists them)")
    table = presets()
    key = name.strip().lower().replace(" ", "_").replace("-", "_")
    if key not in table:
        import difflib
        close = difflib.get_close_matches(key, table, n=3)
        hint = f"; did you mean {', '.join(map(repr, close))}?" if close else ""
        raise ValueError(f"{path} = {name!r} is not a preset{hint} (rtsss presets lists them: "
                         f"{', '.join(table)})")
    return dict(table[key]["material"])


def resolve(material: dict, path: str) -> dict:
    """A material dict with "preset" (and "units") replaced by the preset's keys, the given keys winning."""
    if material.get("preset") is None:   # null: absent, as everywhere in a scene
        if material.get("units") is not None:
            raise ValueError(f"{path}.units: applies to a preset only (it converts the preset's mean free path)")
        return {k: v for k, v in material.items() if k not in ("preset", "units")}
    given = {k: v for k, v in material.items() if k not in ("preset", "units") and v is not None}   # null: absent
    base = lookup(material["preset"], f"{path}.preset")
    units = material.get("units")
    units = "m" if units is None else units   # null: absent, as everywhere in a scene
    if not isinstance(units, str) or units not in UNITS:
        raise ValueError(f"{path}.units = {units!r} is not one of {', '.join(map(repr, UNITS))}")
    base["scale"] = base["scale"] * UNITS[units]
    if given.get("type", "subsurface") != "subsurface":
        raise ValueError(f"{path}.type = {given['type']!r}: a preset is a subsurface material")
    base.update(given)
    return base


def table_text() -> str:
    """The presets as a text table (``rtsss presets``)."""
    rows = ["name            transmission_color     mean free path (mm)      g     ior   source"]
    for name, p in presets().items():
        m = p["material"]
        mfp = [c * m["scale"] * 1e3 for c in m["scattering_color"]]
        rows.append(f"{name:15s} {' '.join(f'{c:.3f}' for c in m['transmission_color']):22s} "
                    f"{' '.join(f'{x:7.3f}' for x in mfp):24s} {m['anisotropy']:.1f}  {m['ior']:.2f}  "
                    f"{p['source']}")
    return "\n".join(rows)
