"""Cave sector (paper §4, DESIGN §7): the DEM scene, its draw log and the element histories."""
