"""Comminution models (DESIGN §8): PSDs, JK breakage, energies, Hardin compression, circuit devices."""
