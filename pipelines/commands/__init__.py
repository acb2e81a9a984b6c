"""Command groups of the ``rbs`` CLI, one module per group."""
