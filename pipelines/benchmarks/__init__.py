"""Benchmarks: scripts that time the stages against baselines run in the same process."""
