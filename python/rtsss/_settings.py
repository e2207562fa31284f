"""Named sets of integrator options: ``rtsss render --settings NAME`` and ``rtsss.settings(NAME)``
(rtsss.options). A module of its own, importing nothing, so that the command line reads it without loading
the native core.

"realtime": the real-time frame of docs/renderer.md (4 profile, 1 transmission and 4 scattering samples,
direct light only, the screen-space lookup `screen`).
"""

SETTINGS: dict = {
    "realtime": {"probe_samples": 4, "transmission_samples": 1, "scattering_samples": 4, "max_depth": 1,
                 "sss_indirect": False, "diffusion_lookup": "screen"},
}
