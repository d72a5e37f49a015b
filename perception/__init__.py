"""Seeing: a pinhole camera, a synthetic renderer of a `World`, and the extractor that turns
photos into conservative obstacle rectangles (paper section III, step 2).

May import `mapping`, numpy and OpenCV; never `planning` (the map is the contract).
"""
