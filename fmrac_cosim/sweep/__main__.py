"""``python -m fmrac_cosim.sweep sweep CONFIG ...`` (the same as ``fmrac-cosim sweep``)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
