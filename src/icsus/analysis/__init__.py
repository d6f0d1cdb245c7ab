"""One module per analysis: linear, modes, sensitivity, sweep, optimize, gsa, Dask, ride and more."""
