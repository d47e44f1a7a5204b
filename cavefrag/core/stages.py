"""The names of the workflow's PSD stages besides the circuit devices' (one place for each)."""

from __future__ import annotations

PRIMARY_STAGE = "primary"
CAVE_STAGES: tuple[str, ...] = ("cave_impact", "cave_shear", "drawpoint")
"""Stage names of the cave, in order: after the air-gap fall, after IMZ shear, after compression."""
CONTRAST_STAGE = "drawpoint_xi1"
"""The drawpoint PSD at ξ = 1 (the contrast curve of Fig. 6)."""
SAG_FEED_STAGE = "sag_feed"
RESERVED_STAGES: tuple[str, ...] = (PRIMARY_STAGE, *CAVE_STAGES, CONTRAST_STAGE, SAG_FEED_STAGE)
"""Workflow stage names besides the devices': a device of one of these names would overwrite that
stage's PSD CSV and summary entry, so they are refused as device names."""
