"""Benchmarks (run as modules, never as timed tests)."""
