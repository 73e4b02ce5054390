"""Session-wide test settings."""

import os

# Ray (tests/test_sweep.py) must bind loopback only and send no usage statistics; it reads these at import time.
os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
