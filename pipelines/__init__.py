"""End-to-end runs, the command line and MLflow tracking (the only layer that talks to MLflow)."""
