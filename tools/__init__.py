"""Helpers outside the shipped package: scene generators for tests and benchmarks,
rendering scripts for documentation frames."""
