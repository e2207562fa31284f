"""``rtsss.options``: the render options, derived from the one table in the C++
core (``src/render/options.h``, exported as ``rtsss._core.option_table()``).

Everything here is computed from that table: the defaults
(``DEFAULT_OPTIONS``), the checks (``check_options``), the names every enum
accepts, the limits shared with the scene reader, and the option tables of
the documentation (``rtsss options --markdown``; a test fails when
docs/renderer.md disagrees with the table).

Renamed options keep their old names as deprecated aliases
(``DEPRECATED_ALIASES``): they still work, with a ``FutureWarning`` naming the
new one.
"""

from __future__ import annotations

import re
import warnings

import numpy as np

from . import _core

OPTION_TABLE: tuple = tuple(_core.option_table())
SPECS: dict = {o["name"]: o for o in OPTION_TABLE}
DEFAULT_OPTIONS: dict = {o["name"]: o["default"] for o in OPTION_TABLE}
ENUM_NAMES: dict = {k: tuple(v) for k, v in _core.enum_names().items()}
INTEGRATORS: tuple = ENUM_NAMES["integrator"]
LIMITS: dict = dict(_core.limits())
MAX_RESOLUTION: int = LIMITS["max_resolution"]
MAX_PIXELS: int = LIMITS["max_pixels"]
MAX_SPP: int = LIMITS["max_spp"]
MAX_THREADS: int = LIMITS["max_threads"]
# World-space bounds derived from float32 ray tracing (src/render/options.h, docs/scene.md "Limits").
# (The core's float32 constants, as the decimal numbers they were written as: 1e16, not 1.0000000272564224e16.)
MAX_COORDINATE: float = float(f"{LIMITS['max_coordinate']:.7g}")
MAX_MEAN_FREE_PATH: float = float(f"{LIMITS['max_mean_free_path']:.7g}")
MAX_RADIANCE: float = float(f"{LIMITS['max_radiance']:.7g}")
RAY_EPSILON_SCALE: float = float(f"{LIMITS['ray_epsilon_scale']:.7g}")   # ray_epsilon(p) = it x (1 + max |p_i|)
RTXCR_SWITCHES: tuple = tuple(n for n in DEFAULT_OPTIONS if n.startswith("rtxcr_"))

# old name -> new name (renamed in 0.2: "boundary" said nothing of which
# boundary, and clashed with the seed's "boundary term", the transmission
# estimator; "profile_samples" counted probe rays).
DEPRECATED_ALIASES: dict = {"boundary": "interface", "profile_samples": "probe_samples"}

from ._settings import SETTINGS  # noqa: E402 - the named option sets (light: the command line reads them too)


def settings(name: str) -> dict:
    """A copy of the named option set (SETTINGS), for rtsss.render(scene, **rtsss.settings("realtime")) or
    rtsss.Session(scene, **rtsss.settings("realtime"))."""
    if not isinstance(name, str) or name not in SETTINGS:
        raise ValueError(f"settings = {name!r} is not one of {', '.join(map(repr, SETTINGS))}")
    return dict(SETTINGS[name])
KNOWN_KEYS: tuple = tuple(DEFAULT_OPTIONS) + tuple(DEPRECATED_ALIASES)


def resolve_aliases(options: dict, *, warn: bool = True) -> dict:
    """``options`` with deprecated names replaced by the new ones (a
    FutureWarning for each); both names at once is an error."""
    out = dict(options)
    for old, new in DEPRECATED_ALIASES.items():
        if old not in out:
            continue
        if new in out:
            raise ValueError(f"{old} and {new} are the same option ({old} is its deprecated name): give only {new}")
        if warn:
            warnings.warn(f"option '{old}' is deprecated: it is now called '{new}'", FutureWarning, stacklevel=4)
        out[new] = out.pop(old)
    return out


def _is_int(v) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))


def check_value(name: str, value):
    """The value of option `name`, converted (numpy scalars to Python), or a
    ValueError naming the option and the value."""
    o = SPECS[name]
    kind = o["kind"]
    if kind == "boolean":
        if not isinstance(value, (bool, np.bool_)):
            raise ValueError(f"{name} = {value!r}: expected true or false")
        return bool(value)
    if kind == "integer":
        lo, hi = o["min"], o["max"]
        if not _is_int(value) or not (lo <= value <= hi):
            raise ValueError(f"{name} = {value!r} is out of range: expected an integer in [{lo}, {hi}]")
        return int(value)
    if kind == "number":
        ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))
        if not ok or not np.isfinite(value) or abs(float(value)) > float(np.finfo(np.float32).max) or value < o["min"]:
            raise ValueError(f"{name} = {value!r} is out of range: expected finite, >= {o['min']:g}")
        return float(value)
    if value not in o["choices"]:
        raise ValueError(f"{name} = {value!r} is not one of {', '.join(map(repr, o['choices']))}")
    return str(value)


def check_options(integrator: str, spp: int, seed: int, threads: int, options: dict) -> dict:
    """Every option with its default filled in, checked; plus integrator,
    spp, seed and threads. ``rtxcr: true`` switches on all five rtxcr_*
    options. Raises ValueError naming the option and the value."""
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator = {integrator!r} is not one of {', '.join(map(repr, INTEGRATORS))}")
    if not _is_int(spp) or not (1 <= spp <= MAX_SPP):
        raise ValueError(f"spp = {spp!r} is out of range: expected an integer in [1, {MAX_SPP}]")
    if not _is_int(seed) or not (0 <= seed < 2 ** 63):
        raise ValueError(f"seed = {seed!r} is out of range: expected an integer in [0, 2^63)")
    if not _is_int(threads) or not (0 <= threads <= MAX_THREADS):
        raise ValueError(f"threads = {threads!r} is out of range: expected an integer in [0, {MAX_THREADS}] "
                         "(0: all cores)")
    unknown = set(options) - set(KNOWN_KEYS)
    if unknown:
        raise ValueError(f"unknown integrator option(s): {', '.join(sorted(unknown))}; "
                         f"known: {', '.join(DEFAULT_OPTIONS)}")
    opts = dict(DEFAULT_OPTIONS, **resolve_aliases(options))
    opts = {k: check_value(k, v) for k, v in opts.items()}
    if opts.pop("rtxcr"):
        for k in RTXCR_SWITCHES:
            opts[k] = True
    if any(opts[k] for k in RTXCR_SWITCHES) and integrator != "rtsss":
        raise ValueError("the rtxcr_* options apply to integrator 'rtsss' only")
    if opts["interface"] in ("index_matched", "smooth_dielectric", "rough_dielectric") and integrator != "randomwalk":
        raise ValueError(f"interface = {opts['interface']!r} is only available with integrator 'randomwalk' "
                         "(the rtsss estimators assume a diffuse or dielectric interface)")
    opts.update(integrator=integrator, spp=int(spp), seed=int(seed), threads=int(threads))
    return opts


# ---------------------------------------------------------------- documentation
def _type_text(o: dict) -> str:
    if o["kind"] == "boolean":
        return "boolean"
    if o["kind"] == "integer":
        hi = o["max"]
        exp = f"10^{len(str(hi)) - 1}" if hi >= 10 ** 6 and str(hi).strip("0") == "1" else str(hi)
        return f"integer [{o['min']}, {exp}]"
    if o["kind"] == "number":
        return f"number >= {o['min']:g}"
    return "string"


def _default_text(o: dict) -> str:
    d = o["default"]
    if o["kind"] == "boolean":
        return f"`{str(d).lower()}`"
    if o["kind"] == "choice":
        return f'`"{d}"`'
    return f"`{d:g}`" if o["kind"] == "number" else f"`{d}`"


def markdown_table() -> str:
    """The option table of docs/renderer.md (between its options markers)."""
    rows = ["| option | type | default | used by | meaning |", "|---|---|---|---|---|"]
    for o in OPTION_TABLE:
        rows.append(f"| `{o['name']}` | {_type_text(o)} | {_default_text(o)} | {o['applies']} | {o['doc']} |")
    old = ", ".join(f"`{a}` (now `{b}`)" for a, b in DEPRECATED_ALIASES.items())
    rows.append("")
    rows.append(f"Deprecated names, still accepted with a warning: {old}.")
    return "\n".join(rows)


BEGIN, END = "<!-- options:begin (rtsss options --update FILE) -->", "<!-- options:end -->"
_MARKED = re.compile(re.escape(BEGIN) + r"\n(.*?)" + re.escape(END), re.S)


def doc_table(text: str) -> str | None:
    """The generated part of a document, between the markers, or None."""
    m = _MARKED.search(text)
    return m.group(1).strip("\n") if m else None


def update_doc(text: str) -> str:
    """`text` with the part between the markers regenerated."""
    if doc_table(text) is None:
        raise ValueError("no options markers (" + BEGIN + " ... " + END + ")")
    return _MARKED.sub(lambda _: f"{BEGIN}\n{markdown_table()}\n{END}", text)


def describe() -> str:
    """One line per option: name, type, default, meaning (``rtsss options``)."""
    return "\n".join(f"{o['name']:22s} {_type_text(o):22s} {o['default']!s:26s} {o['doc']}" for o in OPTION_TABLE)
