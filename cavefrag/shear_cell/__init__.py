"""Annular shear-cell scene (paper §3, docs/design.md §6): setup, slip work, histories, attrition law,
study."""
