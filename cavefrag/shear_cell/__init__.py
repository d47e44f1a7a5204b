"""Annular shear-cell scene (paper §3, DESIGN §6): setup, slip work, histories, attrition law, study."""
