"""Geodesy: the local tangent frame and WGS84 constants."""
