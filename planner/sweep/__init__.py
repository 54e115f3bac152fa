"""``chamferless sweep``: plan, check and simulate over a grid (or a seeded
random sample) of spec values, on Dask, into one table and success-rate maps."""
