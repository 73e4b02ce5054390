"""Session-wide test settings."""

import os
import sys

# Ray (tests/harness/test_sweep.py) must bind loopback only and send no usage statistics; it reads these at import.
os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
# Keep compiled test modules (pytest's assertion rewriting) and package modules between runs even where the
# environment sets PYTHONDONTWRITEBYTECODE: without the cache, collection recompiles every module every time.
sys.dont_write_bytecode = False
