"""The mission of paper section III: flying the plan, and (issue 6) the loop around it.

- ``virtual_point``: V(t), the path travelled at a speed no greater than v (eqs. 1, 15-17).
- ``flight``: a multirotor following V(t), its tracking error and its clearance (assumption 2).
- ``turn_speed``: where and how much V slows before each vertex to keep the error under e_max.
- ``bug1``: the temporary target (paper step 3); ``energy``: the go / return-home rule (step 4).

The mission state machine and its recording are not built yet (issue 6).
May import `mapping`, `planning` and `perception`.
"""

from mapping.jit_cache import configure as _configure_jit_cache

_configure_jit_cache()

