"""``rtsss selfcheck``: a quick numerical self-check of the material library (seconds): the Burley profile's
integral, Henyey-Greenstein's mean cosine, the albedo mapping's round trip, and a small searchlight walk."""


def selfcheck() -> int:
    """Quick numerical self-check of the material library (seconds)."""
    import numpy as np

    from . import lib, validation

    rng = np.random.default_rng()
    checks = []
    # The profile integrates to its albedo.
    A, d = 0.8, 0.37
    r = np.geomspace(1e-6, 60 * d, 200001)
    integral = np.trapezoid(lib.burley_profile(r, A, d) * 2 * np.pi * r, r)
    checks.append(("Burley profile integrates to A", abs(integral - A) < 2e-3 * A))
    # HG mean cosine is g.
    g = 0.7
    cos = lib.sample_hg_cos_theta(rng.random(400000), g)
    checks.append(("HG mean cosine equals g", abs(cos.mean() - g) < 5 * cos.std() / np.sqrt(cos.size)))
    # Albedo mapping round-trips.
    c = np.linspace(0, 1, 101)
    back = lib.transmission_color_from_albedo(lib.single_scattering_albedo(c, 0.3), 0.3)
    checks.append(("albedo mapping round-trips", float(np.max(np.abs(back - c))) < 2e-3))
    # A small searchlight walk agrees with the profile's total albedo order of magnitude.
    sl = validation.searchlight(0.99, photons=20000, threads=1)
    checks.append(("searchlight walk runs", 0.5 < sl.reflectance < 1.0))
    ok = True
    for name, passed in checks:
        print(f"  [{'ok' if passed else 'FAIL'}] {name}")
        ok &= bool(passed)
    return 0 if ok else 1
