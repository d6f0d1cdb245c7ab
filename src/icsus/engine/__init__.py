"""The engine: generated models, statics, the one trajectory builder, simulation, compiled routes."""
