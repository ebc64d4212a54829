"""``python -m vislight`` runs the command line."""

import sys

from vislight.apps.cli import main

if __name__ == "__main__":
    sys.exit(main())
