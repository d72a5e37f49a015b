"""The energy budget of paper step 4: go only if the UAV can reach the temporary target AND
come back home from there, at ``energy_per_m`` J per metre (80 J/m after the paper's
reference [71]).

The way home is the shortest known-safe way from the leg's end (``mission.mission_loop``:
planned in the certified map, or back along the route flown if that is shorter). The check
runs twice: before planning on straight distances (a lower bound: if even that fails, turn
home at once) and on the planned lengths.

A flight is longer than its plan: the UAV starts and stops it off the plan (by up to the
mission's margin, GNSS and tracking), and its track wiggles with the GNSS error it follows.
The energy is spent on the metres flown, so the check allows for both (``overhead``, a
fraction of the planned length, and ``per_flight_m`` for each of the two flights, the leg and
the way home): a check passed by a hair on the planned lengths alone left a UAV 85 m short of
home on a 12 km way back (docs/navigation.md, "The energy").
"""

from __future__ import annotations

from dataclasses import dataclass

from uavplan.mapping.codec import Codec


@dataclass(frozen=True)
class EnergyInput(Codec):
    """What is left (J), the leg (m), the way home from its end (m), the cost (J/m), and what
    the flights may add to the planned lengths: a fraction of them, and metres per flight."""

    available_j: float
    leg_m: float
    home_m: float
    energy_per_m: float
    overhead: float = 0.0
    per_flight_m: float = 0.0


@dataclass(frozen=True)
class EnergyVerdict(Codec):
    """Whether to go, the energy that needs (J: the leg there and the way home) and what is left."""

    go: bool
    needed_j: float
    available_j: float
    leg_m: float
    home_m: float

    @property
    def reason(self) -> str:
        if self.go:
            return f"enough energy: {self.available_j:.0f} J left for {self.needed_j:.0f} J"
        return (
            f"not enough energy to go {self.leg_m:.0f} m and come back {self.home_m:.0f} m: "
            f"needs {self.needed_j:.0f} J, {self.available_j:.0f} J left"
        )

    def json_extras(self) -> dict:
        """Derived values its JSON carries for a reader: ``reason``.

        Returns
        -------
        dict
            ``{"reason": ...}``.
        """
        return {"reason": self.reason}


def check_energy(
    available_j: float,
    leg_m: float,
    home_m: float,
    energy_per_m: float = 80.0,
    overhead: float = 0.0,
    per_flight_m: float = 0.0,
) -> EnergyVerdict:
    """Paper step 4: go iff ``available_j >= energy_per_m * (leg_m + home_m)``, the lengths
    first grown by what the flights add to them: ``(leg_m + home_m) * (1 + overhead)`` and
    ``per_flight_m`` for each flight that is not empty.

    Parameters
    ----------
    available_j : float
        Energy left (J).
    leg_m, home_m : float
        The leg to fly and the way home from its end (m).
    energy_per_m : float
        The cost of flight (J/m; 80 after the paper's reference [71]).
    overhead : float
        The flights' length beyond their plans, a fraction of the planned lengths.
    per_flight_m : float
        What each flight adds at its ends (m).

    Returns
    -------
    EnergyVerdict
        Whether to go, what it needs (J), what is left, and a reason to print.

    Raises
    ------
    ValueError
        A negative energy, distance or cost.
    """
    if min(available_j, leg_m, home_m, energy_per_m, overhead, per_flight_m) < 0:
        raise ValueError("energy, distances, energy per metre and the flights' allowance must be >= 0")
    flights = (leg_m > 0) + (home_m > 0)
    needed = energy_per_m * ((leg_m + home_m) * (1 + overhead) + flights * per_flight_m)
    return EnergyVerdict(available_j >= needed, needed, available_j, leg_m, home_m)
