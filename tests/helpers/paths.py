"""Where things are, for tests: the repository root, the test helpers and the examples."""

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
HELPERS = REPO / "tests" / "helpers"
EXAMPLES = REPO / "examples"
TASKS = REPO / "tasks"
