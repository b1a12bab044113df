"""Validation case `bouscasse-2013`: see `sloshsph.validation` for what it compares and with what.

    python validation/bouscasse_2013.py [--quick]

is the same as `sloshsph validate bouscasse-2013 [--quick]`: it writes validation/RESULTS.md,
validation/figures/ and validation/results/bouscasse-2013.json.
"""

import sys

from sloshsph.cli import app

if __name__ == "__main__":
    app(["validate", "bouscasse-2013", *sys.argv[1:]])
