"""``python -m analysis DATA_DIR [OUT_DIR]``: the same as ``pastil figures``."""

import sys

from pastil.cli import main

sys.exit(main(["figures", *sys.argv[1:2], *(["--out", sys.argv[2]] if len(sys.argv) > 2 else [])]))
