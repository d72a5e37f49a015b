"""The navigation strategies' own state machines: Bug1 and free-space."""
