"""The mission log: MCAP writing and reading, replay, the Foxglove messages and layout."""
