"""Benchmarking the methods as the paper does: the bench, its store, the metrics, the report."""
