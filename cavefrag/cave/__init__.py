"""Cave sector (paper §4, docs/design.md §7): the DEM scene, its draw log and the element histories."""
