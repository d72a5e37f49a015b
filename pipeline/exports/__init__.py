"""What a plan is written as: autopilot files, GeoJSON and PNG plots."""
