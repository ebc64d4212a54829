"""``python -m vislight.apps.study``: the same as ``vislight study``."""

import sys

from vislight.apps.study import main

sys.exit(main())
