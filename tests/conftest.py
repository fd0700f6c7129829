import os
import shutil

import pytest

# the driver's test kinds (driver/testing.py: probe) run in this process, its workers and subprocesses
os.environ["AVDRIVER_TEST_KINDS"] = "1"


@pytest.fixture(scope="session")
def m2_available() -> None:
    if shutil.which("M2") is None:
        pytest.fail("Macaulay2 (M2) is not installed; run `make deps`")
