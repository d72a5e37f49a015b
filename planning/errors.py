"""Typed planning failures, each with a message a user can act on (never a silent empty path)."""


class PlanningError(Exception):
    """Base class: the problem is well-formed but has no safe answer."""


class StartTooCloseError(PlanningError):
    """The start (or goal) is closer than rho to an obstacle side, or inside an obstacle.

    Paper assumption (5): the departure point keeps rho from every obstacle; the target
    must too (section III, step 1).
    """

    def __init__(self, which: str, point, obstacle: str, distance: float, rho: float, inside: bool = False):
        self.which, self.point, self.obstacle = which, tuple(point), obstacle
        self.distance, self.rho, self.inside = distance, rho, inside
        where = f"inside {obstacle}" if inside else f"{distance:.3f} m from {obstacle}"
        super().__init__(
            f"{which} ({point[0]:.3f}, {point[1]:.3f}) is {where}; it must keep rho = {rho:g} m "
            f"from every obstacle (paper assumption 5)"
        )


class GoalTooCloseError(StartTooCloseError):
    """The goal is closer than rho to an obstacle side, or inside an obstacle."""


class OutsideBoundaryError(PlanningError):
    """The start or the goal lies outside the map's boundary."""


class NoPathError(PlanningError):
    """No admissible path joins start and goal: the goal is enclosed or passages are too narrow."""

    def __init__(self, start, goal, rho: float, reachable: int, vertices: int):
        self.start, self.goal, self.rho = tuple(start), tuple(goal), rho
        self.reachable, self.vertices = reachable, vertices
        super().__init__(
            f"no admissible path from ({start[0]:.3f}, {start[1]:.3f}) to ({goal[0]:.3f}, {goal[1]:.3f}) "
            f"with rho = {rho:g} m: the goal is enclosed, or every passage toward it is narrower than "
            f"2 rho = {2 * rho:g} m (or so little wider that no interest point lies in it; "
            f"{reachable} of {vertices} graph vertices are reachable from the start)"
        )
