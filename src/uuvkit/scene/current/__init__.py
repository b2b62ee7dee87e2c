"""Current fields: definition, CF NetCDF reader, examples, compiled kernel."""
