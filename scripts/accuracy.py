"""Regenerates docs/accuracy.md, accuracy.png and accuracy.parquet: every accuracy knob's
error against an analytic or converged reference vs seconds, and the presets measured.
The same as `sesp bench accuracy`; the work is in `sesp.accuracy`.

    python scripts/accuracy.py [--quick] [--out docs]
"""

import sys

from sesp.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", "accuracy", *sys.argv[1:]]))
