"""Layer 7: studies built on the simulation and analysis layers."""
