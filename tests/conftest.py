import secrets
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))


@pytest.fixture
def rng(request):
    """A numpy Generator with a FRESH seed for every test; the seed is printed
    (and shown on failure) so that a failing run can be replayed with
    RTSSS_TEST_SEED=<seed>."""
    import os
    seed = int(os.environ.get("RTSSS_TEST_SEED", secrets.randbits(63)))
    print(f"seed for {request.node.name}: {seed}")
    request.node.user_properties.append(("seed", seed))
    return np.random.default_rng(seed)


def pytest_runtest_makereport(item, call):
    if call.when == "call" and call.excinfo is not None:
        for k, v in item.user_properties:
            if k == "seed":
                item.add_report_section("call", "seed", f"RTSSS_TEST_SEED={v}")
