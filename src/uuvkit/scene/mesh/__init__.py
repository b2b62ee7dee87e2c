"""Closed triangle meshes: definition, field, compiled kernel (BVH)."""
