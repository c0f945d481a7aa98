"""Benchmarks (``make bench``): where the time goes, each figure as the median
of repeated runs and as a ratio to a baseline measured in the same run."""
