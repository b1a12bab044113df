"""Validation case `dam-break-buchner`: see `sloshsph.validation` for what it compares and with what.

    python validation/dam_break_buchner.py [--quick]

is the same as `sloshsph validate dam-break-buchner [--quick]`: it writes validation/RESULTS.md,
validation/figures/ and validation/results/dam-break-buchner.json.
"""

import sys

from sloshsph.cli import app

if __name__ == "__main__":
    app(["validate", "dam-break-buchner", *sys.argv[1:]])
