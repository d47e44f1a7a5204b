"""Comminution models (docs/design.md §8): PSDs, JK breakage, energies, Hardin compression,
circuit devices."""
