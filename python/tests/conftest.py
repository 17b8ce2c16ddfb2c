import os
import shutil

import pytest


@pytest.fixture(scope="session")
def cli():
    """The sratrl command next to this build (ctest sets SRATRL_CLI); skipped only when run outside ctest."""
    path = os.environ.get("SRATRL_CLI") or shutil.which("sratrl")
    if not path:
        pytest.skip("SRATRL_CLI not set (run through ctest)")
    return path
