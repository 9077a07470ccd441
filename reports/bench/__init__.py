"""Benchmarks (timings, not tests), run by ``fuzzytrack bench``."""
