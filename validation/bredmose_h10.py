"""Validation case `bredmose-h10`: see `sloshsph.validation` for what it compares and with what.

    python validation/bredmose_h10.py [--quick]

is the same as `sloshsph validate bredmose-h10 [--quick]`: it writes validation/RESULTS.md,
validation/figures/ and validation/results/bredmose-h10.json.
"""

import sys

from sloshsph.cli import app

if __name__ == "__main__":
    app(["validate", "bredmose-h10", *sys.argv[1:]])
