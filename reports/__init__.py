"""What fuzzytrack writes and prints: the command line, the report, figures, benchmarks."""
