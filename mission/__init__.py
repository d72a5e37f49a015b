"""The mission of paper section III, steps 1-7 (docs/ARCHITECTURE.md, "The data flow of one mission iteration").

- ``mission_loop``: the loop as named steps over the stages; its ``Outcome``.
- ``stages``: the stages as pure functions and their registry ``STAGES``.
- ``navigation``: paper step 3 by a strategy (free-space, Bug1, the paper's closest point);
  ``free_space``, ``bug1``, ``targets``: the strategies and the reachable region;
  ``no_path``: the proof that no rho-safe way exists, from the walls seen.
- ``energy``: the go / return-home rule (step 4).
- ``virtual_point``: V(t), the path travelled at a speed no greater than v (eqs. 1, 15-17).
- ``flight``: a multirotor following V(t), its tracking error and its clearance (assumption 2).
- ``turn_speed``: where and how much V slows before each vertex to keep the error under e_max.

May import `mapping`, `planning` and `perception`; the recording is in `pipeline`.
"""
