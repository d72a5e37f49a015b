"""The mission loop of paper section III: Bug1 targets, energy budget, flight simulation.

Not built yet (issues 4 and 6). May import `mapping`, `planning` and `perception`.
"""
