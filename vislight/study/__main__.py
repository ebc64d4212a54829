"""``python -m vislight.study``: the same as ``vislight study``."""

import sys

from . import main

sys.exit(main())
