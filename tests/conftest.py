import os
import shutil

import pytest

# the driver's test kinds (driver/testing.py: probe) run in this process, its workers and subprocesses
os.environ["AVDRIVER_TEST_KINDS"] = "1"
# one BLAS thread per test process: pytest -n 2 already fills both cores, and OpenBLAS's spinning
# threads on a busy core double the CPU time of the numpy tests (set before numpy is imported)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


@pytest.fixture(scope="session")
def m2_available() -> None:
    if shutil.which("M2") is None:
        pytest.fail("Macaulay2 (M2) is not installed; run `make deps`")
