"""``uavplan bench gates``: where this camera and noise decide a gate, against where the labels say
a sensor with the stated pose margins could.

A gate scene (``mapping.scenes.families.gate_scene``: a courtyard round the target, one gate in
its far wall, turned and built at random) is drawn for every width and seed; each strategy flies
it (``pipeline.bench.missions.one_mission``). Per strategy and width: how many missions reached,
proved no path, or ended ``unresolved``, and how many were wrong by the GEOS label. From these,
the product's own edges: the **narrowest certified** width (from it upwards every mission
reached) and the **widest proven** width (up to it every mission proved the gate closed), beside
the labels' edges, ``2 (rho - m)`` and ``2 (rho + m)`` (``mapping.scenes.labels``). Writes
``DIR/gates.json`` and ``DIR/gates.png`` (the shares by width, the labels' edges drawn).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from uavplan.mapping.scenes.families import RHO, draw_walls, gate_scene
from uavplan.pipeline.bench.missions import QUICK_CAMERA, mission_item, one_mission, right
from uavplan.pipeline.bench.tables import print_table
from uavplan.pipeline.files import write_json
from uavplan.pipeline.parallel import map_runs

GATE_SEED = 77  # the scenes' second seed word: gate scenes apart from the gap family's draws
ENDINGS = ("reached", "no_path", "unresolved")


def gate_items(widths: list[float], seeds: int, strategies: list[str], quick: bool, seed_base: int = 0) -> list[dict]:
    """The runs: one gate scene per width and seed, flown by each strategy.

    Parameters
    ----------
    widths : list of float
        Gate widths (m).
    seeds : int
        Scenes per width (seeds ``seed_base`` ..).
    strategies : list of str
        ``Strategy`` values.
    quick : bool
        Photos of 320 x 240 pixels.
    seed_base : int
        The first seed.

    Returns
    -------
    list of dict
        Items for ``one_mission``, each with its ``width``.
    """
    items = []
    for w in widths:
        for seed in range(seed_base, seed_base + seeds):
            rng = np.random.default_rng([seed, GATE_SEED])
            angle, build, thickness = draw_walls(rng)
            raw = gate_scene(rng, w, angle, build, thickness, f"gate {w:g} m, seed {seed}")
            if quick:
                raw = {**raw, "camera": dict(QUICK_CAMERA)}
            for st in strategies:
                items.append(mission_item(f"gate_{w:g}_{seed}", "gate", raw, "gate", seed, st, width=w))
    return items


def one_gate(item: dict) -> dict:
    """One run: ``one_mission``'s row with the gate's width (module level: picklable).

    Parameters
    ----------
    item : dict
        An item of ``gate_items``.

    Returns
    -------
    dict
        The row.
    """
    return {**one_mission(item), "width": item["width"]}


def edges(rows: list[dict]) -> dict:
    """Per strategy: endings by width, wrong claims, and the product's edges.

    ``narrowest_certified_m``: the least width from which every mission at it and every wider
    one reached (None if the widest did not); ``widest_proven_m``: the greatest width up to which
    every mission proved no path (None if the narrowest did not).

    Parameters
    ----------
    rows : list of dict
        Rows of ``one_gate``.

    Returns
    -------
    dict
        Strategy -> {"by_width": {width: {ending: count, "wrong": count}}, edges}.
    """
    out = {}
    for st in dict.fromkeys(r["strategy"] for r in rows):
        sel = [r for r in rows if r["strategy"] == st]
        widths = sorted({r["width"] for r in sel})
        by = {}
        for w in widths:
            at = [r for r in sel if r["width"] == w]
            by[w] = {e: sum(r["outcome"] == e for r in at) for e in ENDINGS}
            by[w]["other"] = len(at) - sum(by[w][e] for e in ENDINGS)
            by[w]["wrong"] = sum(not right(r) for r in at)
            by[w]["missions"] = len(at)
        certified = None
        for w in reversed(widths):
            if by[w]["reached"] != by[w]["missions"]:
                break
            certified = w
        proven = None
        for w in widths:
            if by[w]["no_path"] != by[w]["missions"]:
                break
            proven = w
        out[st] = {"by_width": by, "narrowest_certified_m": certified, "widest_proven_m": proven}
    return out


def plot(result: dict, label_edges: tuple[float, float], png: Path) -> None:
    """The share of each ending by gate width, one panel per strategy, the labels' edges drawn.

    Parameters
    ----------
    result : dict
        ``edges``' output.
    label_edges : (float, float)
        The labels' provable and certifiable edges, ``2 (rho - m)`` and ``2 (rho + m)`` (m).
    png : Path
        The PNG to write.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(result), 1, figsize=(9, 3.2 * len(result)), dpi=110, squeeze=False)
    colours = {"reached": "tab:green", "no_path": "tab:blue", "unresolved": "tab:orange", "other": "0.6"}
    for ax, (st, res) in zip(axes[:, 0], result.items()):
        widths = list(res["by_width"])
        bottom = np.zeros(len(widths))
        for e, colour in colours.items():
            share = np.array([res["by_width"][w][e] / res["by_width"][w]["missions"] for w in widths])
            ax.bar(widths, share, bottom=bottom, width=0.8 * min(np.diff(widths), default=1.0), color=colour, label=e)
            bottom += share
        for w in widths:
            if res["by_width"][w]["wrong"]:
                wrong = res["by_width"][w]["wrong"]
                ax.annotate(f"{wrong} wrong", (w, 0.98), ha="center", va="top", rotation=90, fontsize=6, color="red")
        for x, text in zip(label_edges, ("labels: provable below", "labels: certifiable from")):
            ax.axvline(x, color="k", linestyle="--", linewidth=0.9)
            ax.annotate(text, (x, 0.5), rotation=90, fontsize=7, ha="right", va="center")
        ax.axvline(2 * RHO, color="0.4", linewidth=0.8)
        ax.set_title(f"{st}: endings by gate width (2 rho = {2 * RHO:g} m)", fontsize=9)
        ax.set_ylabel("share of scenes")
        ax.legend(fontsize=7, loc="lower right")
    axes[-1, 0].set_xlabel("gate width (m)")
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)


def run_gates_bench(
    widths: list[float],
    seeds: int = 3,
    strategies: list[str] | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    out: str = "out/bench_gates",
    quick: bool = False,
    seed_base: int = 0,
) -> int:
    """``uavplan bench gates``: each strategy on gates of each width; the product's edges beside
    the labels'.

    Parameters
    ----------
    widths : list of float
        Gate widths (m).
    seeds : int
        Scenes per width.
    strategies : list of str, optional
        The strategies (default free-space and bug1).
    workers : int
        Worker processes (1: in this process).
    scheduler : str, optional
        A Dask scheduler address to run on; None: local.
    out : str
        The folder for the JSON and the PNG.
    quick : bool
        Photos of 320 x 240 pixels.
    seed_base : int
        The first seed.

    Returns
    -------
    int
        Exit code: 0 when no mission made a wrong claim (``no_path`` with a way, ``reached``
        without) and none touched a wall, else 1. (``unresolved`` outside the band is counted in
        the table, not failed on: the edges say where it happens.)
    """
    from uavplan.mission.navigation import Strategy

    strategies = strategies or [Strategy.FREE_SPACE.value, Strategy.BUG1.value]
    items = gate_items(widths, seeds, strategies, quick, seed_base)
    t0 = time.perf_counter()
    rows = map_runs(one_gate, items, workers=workers, scheduler=scheduler, desc="gates")
    wall = time.perf_counter() - t0
    margin = next(r["margin_m"] for r in rows if r["margin_m"] is not None)
    proof_margin = next(r["proof_margin_m"] for r in rows if r.get("proof_margin_m") is not None)
    label_edges = (2 * (RHO - proof_margin), 2 * (RHO + margin))
    result = edges(rows)
    table = [["strategy", "width m", "label", "reached", "no_path", "unresolved", "other", "wrong"]]
    for st, res in result.items():
        for w, c in res["by_width"].items():
            labels = sorted({r["label"] for r in rows if r["strategy"] == st and r["width"] == w})
            table.append(
                [st, f"{w:g}", ",".join(labels)] + [str(c[e]) for e in (*ENDINGS, "other", "wrong")],
            )
    print_table(table)
    print()
    low, high = label_edges
    print(
        f"labels (m = {margin:.2f} m, e = {proof_margin:.2f} m): provable below {low:.2f} m, "
        f"certifiable from {high:.2f} m"
    )
    for st, res in result.items():

        def f(v):
            return "none" if v is None else f"{v:g} m"

        print(f"{st}: narrowest certified {f(res['narrowest_certified_m'])}, widest proven {f(res['widest_proven_m'])}")
    contacts = sum(1 for r in rows if r["min_clearance_m"] is not None and r["min_clearance_m"] <= 0)
    claims = sum(1 for r in rows if r["outcome"] in ("reached", "no_path") and not right(r))
    print(f"wrong claims {claims}, contacts {contacts}; wall time {wall:.0f} s for {len(rows)} missions")
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    write_json(
        folder / "gates.json",
        {
            "rows": rows,
            "edges": {st: {k: v for k, v in res.items() if k != "by_width"} for st, res in result.items()},
            "by_width": {st: {f"{w:g}": c for w, c in res["by_width"].items()} for st, res in result.items()},
            "label_edges_m": list(label_edges),
            "margin_m": margin,
            "proof_margin_m": proof_margin,
            "wrong_claims": claims,
            "contacts": contacts,
            "quick": quick,
            "seeds": seeds,
            "seed_base": seed_base,
            "wall_s": wall,
        },
    )
    plot(result, label_edges, folder / "gates.png")
    print(f"wrote: {folder / 'gates.json'}, {folder / 'gates.png'}")
    return 0 if claims == 0 and contacts == 0 else 1
