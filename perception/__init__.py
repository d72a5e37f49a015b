"""Seeing: the camera model, synthetic rendering and conservative obstacle extraction.

Not built yet (issue 5). May import `mapping`, numpy and OpenCV; never `planning`.
"""
