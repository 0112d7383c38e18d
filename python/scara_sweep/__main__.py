"""``python -m scara_sweep``: see ``scara_sweep.cli``."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
