"""Convergence (speed against accuracy), uncertainty and sensitivity studies."""
