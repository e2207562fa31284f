"""rtsss: ray-traced subsurface scattering.

``rtsss.lib`` exposes the header-only material library (include/rtsss) as
vectorised numpy functions; ``rtsss.validation`` holds the Monte Carlo
references the library is checked against.
"""

from ._core import __version__  # noqa: F401
from . import lib, validation  # noqa: F401
