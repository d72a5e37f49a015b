"""Baselines the paper compares with (APF, grid search) and the exhaustive reference graph."""
