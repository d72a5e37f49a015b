"""How the planner's small compiled helpers are built (``@njit(**LEAF)``).

numba's reference counting (NRT) increments and decrements every array argument, atomically,
at each call from one compiled function to another. The visibility bound's sweep calls small
helpers per cell, block and side, and the eq. (9) test one per cell: on a ring of 5000 sides
those atomics were a fifth of the search's samples in ``perf``. A helper that allocates
nothing needs no NRT, and compiled without it its calls carry none (numba refuses to compile
one that allocates without NRT, so the flag cannot hide a leak). Kernels that allocate (the
search itself, which hands ``visibility_bounds`` its scratch; the batch tests called from
Python) keep it.
"""

LEAF = {"cache": True, "_nrt": False}  # numba options of a compiled helper that allocates nothing
