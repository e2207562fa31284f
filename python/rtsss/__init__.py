"""rtsss: ray-traced subsurface scattering.

* ``rtsss.lib``: the header-only material library (include/rtsss) as
  vectorised numpy functions;
* ``rtsss.Scene`` / ``rtsss.load_scene``: scenes from JSON, glTF or numpy
  arrays (docs/scene.md);
* ``rtsss.render``: the CPU reference renderer with the ``rtsss``,
  ``randomwalk`` and ``path`` integrators;
* ``rtsss.validation``: the Monte Carlo references the library is checked
  against; ``rtsss.compare``: image comparison metrics.
"""

from ._core import __version__  # noqa: F401
from . import lib, validation  # noqa: F401
from .rendering import RenderResult, render  # noqa: F401
from .scene import Scene, SceneError, load_scene  # noqa: F401
