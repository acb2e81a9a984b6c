"""CLI commands (placeholder until implemented)."""

from ..cli import app  # noqa: F401
