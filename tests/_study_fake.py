"""Fake study experiments for tests/test_batch.py: rows that say where and when they ran."""

from __future__ import annotations

import os
import time


def run(config, log):
    t0 = time.time()
    time.sleep(0.3)
    log(f"fake ran in {os.getpid()}")
    return [{"experiment": "fake", "variant": str(os.getpid()), "start": t0, "end": time.time()}]
