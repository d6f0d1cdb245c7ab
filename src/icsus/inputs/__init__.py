"""The inputs of a run: road profiles, manoeuvres, the metric table and the comfort weightings."""
