"""Seabed grids: definition, field, compiled kernel."""
