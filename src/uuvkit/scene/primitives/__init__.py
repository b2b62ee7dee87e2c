"""Exact primitives (sphere, cylinder, disk, box): definition, gaps, compiled kernels, index."""
