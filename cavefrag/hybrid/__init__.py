"""Hybrid prediction (paper §4.1, DESIGN §9): element loadings, products, windows, back-analysis."""
