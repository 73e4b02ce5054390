"""Sub-commands of the ``lh-bench`` CLI, one module each."""
