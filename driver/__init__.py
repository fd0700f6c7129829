"""Python driver for the project's Macaulay2 packages.

The algebra lives in the M2 packages; this package starts M2 jobs, keeps their
results, and compares them with the numbers printed in the papers.
"""

from pathlib import Path

__version__ = "0.1.0"

#: the checkout this driver belongs to (the M2 packages and tables/ live here)
REPO_ROOT = Path(__file__).resolve().parent.parent
