import shutil

import pytest


@pytest.fixture(scope="session")
def m2_available() -> None:
    if shutil.which("M2") is None:
        pytest.fail("Macaulay2 (M2) is not installed; run `make deps`")
