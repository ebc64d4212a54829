"""The accuracy-versus-time study: the same as ``vislight study``.

Usage::

    python benchmarks/study.py [--quick] [--output DIR] [--only interpolation,specular]

See ``docs/accuracy.md`` for what it measures and how to read it.
"""

from __future__ import annotations

import sys

from vislight.apps.study import main

if __name__ == "__main__":
    sys.exit(main())
