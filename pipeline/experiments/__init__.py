"""``uavplan experiments``: the paper's figures and the flight grid."""
