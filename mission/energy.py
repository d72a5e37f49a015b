"""The energy budget of paper step 4: go only if the UAV can reach the temporary target AND
come back home, at ``energy_per_m`` J per metre (80 J/m after the paper's reference [71]).

The way home is a route known to be safe: back along this leg, then along the way already
flown (its length so far). The check runs twice: before planning on the straight distance
(a lower bound: if even that fails, turn home at once) and on the planned path's length.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class EnergyVerdict:
    """Whether to go, the energy that needs (J: the leg there and the way home) and what is left."""

    go: bool
    needed_j: float
    available_j: float
    leg_m: float
    home_route_m: float

    @property
    def reason(self) -> str:
        if self.go:
            return f"enough energy: {self.available_j:.0f} J left for {self.needed_j:.0f} J"
        return (f"not enough energy to go {self.leg_m:.0f} m and come back {self.leg_m + self.home_route_m:.0f} m: "
                f"needs {self.needed_j:.0f} J, {self.available_j:.0f} J left")

    def to_dict(self) -> dict:
        return {**asdict(self), "reason": self.reason}

    @classmethod
    def from_dict(cls, data: dict) -> "EnergyVerdict":
        return cls(**{k: data[k] for k in ("go", "needed_j", "available_j", "leg_m", "home_route_m")})


def check_energy(available_j: float, leg_m: float, home_route_m: float, energy_per_m: float = 80.0) -> EnergyVerdict:
    """Go iff ``available_j >= energy_per_m * (leg + leg + home_route)``."""
    if min(available_j, leg_m, home_route_m, energy_per_m) < 0:
        raise ValueError("energy, distances and energy per metre must be >= 0")
    needed = energy_per_m * (2 * leg_m + home_route_m)
    return EnergyVerdict(available_j >= needed, needed, available_j, leg_m, home_route_m)
