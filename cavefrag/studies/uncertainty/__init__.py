"""How far to trust a forecast: uncertain inputs, their samples, their propagation and the study."""
