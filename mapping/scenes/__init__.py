"""Seeded worlds and scenes: random rectangles, the paper's world, the navigation traps."""
