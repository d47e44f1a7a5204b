"""Hybrid prediction (paper §4.1, docs/design.md §9): element loadings, products, windows, back-analysis."""
