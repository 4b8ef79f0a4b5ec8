import sys

from pastil.cli import main

sys.exit(main())
