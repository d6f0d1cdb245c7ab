"""Exports of a model to other programs (MuJoCo MJCF)."""
