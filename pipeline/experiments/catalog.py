"""``uavplan experiments NAME``: one entry point for the paper's figures and the flight grid.

Each experiment writes PNG plots and ``DIR/NAME.json`` under DIR and prints a summary; ``all``
runs every one and writes ``DIR/index.md`` (our numbers beside the paper's). Runs are seeded;
``--quick`` is the size the tests use.
"""

from __future__ import annotations

from pathlib import Path

from uavplan.pipeline.experiments import flight, paper
from uavplan.planning.interest_points.planner import warm_up

NAMES = ("fig8", "fig9", "fig15", "fig16", "fig12", "fig14", "turns", "all")
QUICK_RUNS = 32  # fig8/fig9 worlds in --quick (2 per obstacle count)


def run_experiments(
    name: str,
    out: Path,
    *,
    runs: int | None = None,
    seed: int = 0,
    workers: int = 1,
    scheduler: str | None = None,
    quick: bool = False,
) -> bool:
    """Run ``name`` (or ``all``); True when every claim it checks held.

    Parameters
    ----------
    name : str
        An experiment's name, or ``all``.
    out : Path
        The folder the figures and JSON go to.
    runs : int, optional
        Runs per configuration (default: the experiment's).
    seed : int
        The random seed (nothing else random is read).
    workers : int
        Worker processes (1: in this process).
    scheduler : str, optional
        A Dask scheduler address (``tcp://host:8786``) to run on; None: local.
    quick : bool
        Fewer and smaller runs (for CI and a first look).

    Returns
    -------
    bool
        Whether every claim held.
    """
    out.mkdir(parents=True, exist_ok=True)
    warm_up()
    names = [n for n in NAMES if n != "all"] if name == "all" else [name]
    runs = runs or (QUICK_RUNS if quick else 2600)
    repeats = 1 if quick else 3
    results: dict = {}
    held = []
    if {"fig8", "fig9"} & set(names):
        rows = paper._obstructed_runs(runs, seed, workers, scheduler)
        if "fig8" in names:
            results["fig8"] = paper.fig8(out, rows)
            f8 = results["fig8"]  # the comparative claim; misses of ours are listed, not hidden
            held.append(f8["ours_success_on_solvable"] >= f8["apf_success_on_solvable"])
        if "fig9" in names:
            results["fig9"] = paper.fig9(out, rows)
            held.append(results["fig9"]["ours_never_longer"])
    if "fig15" in names:
        results["fig15"] = paper.fig15(out, repeats, workers, scheduler, quick)
    if "fig16" in names:
        results["fig16"] = paper.fig16(out, repeats, workers, scheduler, quick)
    for n in ("fig12", "fig14", "turns"):
        if n in names:
            held.append(flight.EXPERIMENTS[n](out, quick=quick))
    if name == "all":
        paper.index(out, results)
    print(f"wrote: {out}/")
    return all(held)
