"""rtsss: ray-traced subsurface scattering.

* ``rtsss.lib``: the header-only material library (include/rtsss) as
  vectorised numpy functions;
* ``rtsss.Scene`` / ``rtsss.load_scene``: scenes from JSON, glTF or numpy
  arrays (docs/scene.md);
* ``rtsss.render``: the reference renderer (CPU, or CUDA) with the ``rtsss``,
  ``randomwalk`` and ``path`` integrators;
* ``rtsss.denoise``: Intel Open Image Denoise on a render's colour,
  albedo and normal (``rtsss.denoiser``; needs pyoidn);
* ``rtsss.validation``: the Monte Carlo references the library is checked
  against; ``rtsss.compare``: image comparison metrics.
"""

# The public names are imported on first use (PEP 562), so that ``import rtsss.cli`` stays light: the
# command line installs its Ctrl-C handling within milliseconds of starting, before numpy and the rest
# load (a Ctrl-C during those imports gave a traceback: issue 11).
_LAZY = {"__version__": "_core", "lib": "lib", "validation": "validation", "RenderResult": "rendering",
         "render": "rendering", "Session": "session", "Scene": "scene", "SceneError": "scene", "load_scene": "scene", "denoise": "denoiser",
         "settings": "options"}
__all__ = list(_LAZY)


def __getattr__(name):
    if name not in _LAZY:
        raise AttributeError(f"module 'rtsss' has no attribute {name!r}")
    import importlib
    module = importlib.import_module(f".{_LAZY[name]}", __name__)
    value = module if _LAZY[name] == name else getattr(module, name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
