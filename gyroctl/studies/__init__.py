"""Studies built on the simulation and analysis layers (see the layers in docs/develop.md)."""
