"""Planted bugs in the safety-critical code, each run against the tests that should catch it.

    python tests/mutants.py            # every mutant (long: each one recompiles the kernels)
    python tests/mutants.py --list     # the list
    python tests/mutants.py --only proof_disk_rho,search_floor_loose

Each mutant replaces one exact piece of text in one file of the work tree, runs its test files
(``pytest -x -q``), and puts the file back whatever happens. A mutant is *caught* when the tests
fail, *survived* when they pass, *stale* when its text is no longer in the file (the code moved:
update the mutant). The run prints one line per mutant and exits 1 on any survivor or stale
mutant. It is not part of the suite (time); run it after changing a safety-critical function
(README, For contributors).
"""

from __future__ import annotations

import argparse
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutant:
    name: str
    kind: str  # which safety claim it attacks
    path: str
    old: str
    new: str
    tests: tuple[str, ...]


MUTANTS = (
    Mutant(
        "region_clearance_not_measured_again",
        "reported clearance",
        "planning/interest_points/planner.py",
        "    if region is not None and clearance >= region.reach_m:",
        "    if False:",
        ("tests/planning/test_budget_region.py",),
    ),
    Mutant(
        "region_search_past_its_budget",
        "search budget",
        "planning/interest_points/planner.py",
        "WAY_CAP, region.budget_m / floor_m)",
        "WAY_CAP, 2.0 * region.budget_m / floor_m)",
        ("tests/planning/test_budget_region.py",),
    ),
    Mutant(
        "region_sides_judged_by_their_nearest_end",
        "search budget",
        "planning/interest_points/budget_region.py",
        "near = (f_a + f_b) / 2.0 - length <= budget_m + 2.0 * reach",
        "near = np.minimum(f_a, f_b) <= budget_m + 2.0 * reach",
        ("tests/planning/test_budget_region.py",),
    ),
    Mutant(
        "exact_budget_discs_without_their_radius",
        "search budget",
        "planning/exact/method.py",
        "return focal_sums(centres, start, goal) <= (budget_m + 2.0 * r) * (1.0 + 1e-9) + 1e-9",
        "return focal_sums(centres, start, goal) <= budget_m * (1.0 + 1e-9) + 1e-9",
        ("tests/planning/test_exact.py",),
    ),
    Mutant(
        "exact_budget_result_kept",
        "search budget",
        "planning/exact/method.py",
        "if not keep.all() and not length <= budget_m * (1.0 + 1e-9):",
        "if False:",
        ("tests/planning/test_exact.py",),
    ),
    Mutant(
        "budget_reach_in_seconds",
        "search budget",
        "planning/search/lazy_search.py",
        "reach = (budget_s - g[u]) / inv_speed if",
        "reach = (budget_s - g[u]) if",
        ("tests/planning/test_planner.py",),
    ),
    Mutant(
        "budget_failure_kept",
        "search budget",
        "planning/interest_points/planner.py",
        "        if path_indices(prev):\n            return g, prev, expansions, tested, pruned",
        "        if True:\n            return g, prev, expansions, tested, pruned",
        ("tests/planning/test_planner.py",),
    ),
    Mutant(
        "budget_bin_at_its_far_angle",
        "search budget",
        "planning/search/visibility_bound.py",
        "np.arange(N_BINS // 2 + 1) - 2, 0)",
        "np.arange(N_BINS // 2 + 1), 0)",
        ("tests/planning/test_planner.py", "tests/planning/test_visibility_bound.py"),
    ),
    Mutant(
        "proof_disk_rho",
        "no-path proof",
        "mission/no_path.py",
        "rho - ev[:, 2], quad_segs",
        "rho + 0 * ev[:, 2], quad_segs",
        ("tests/mission/test_proof_edges.py",),
    ),
    Mutant(
        "proof_disk_half_u",
        "no-path proof",
        "mission/no_path.py",
        "rho - ev[:, 2], quad_segs",
        "rho - 0.5 * ev[:, 2], quad_segs",
        ("tests/mission/test_proof_edges.py",),
    ),
    Mutant(
        "proof_target_in_disk_ignored",
        "no-path proof",
        "mission/no_path.py",
        "    if forbidden.covers(goal):",
        "    if False:",
        ("tests/mission/test_proof_edges.py", "tests/pipeline/test_mission.py"),
    ),
    Mutant(
        "search_floor_loose",
        "eq. (9) in the search",
        "planning/interest_points/planner.py",
        "floor_d = clearance_floor(problem.rho)\n",
        "floor_d = clearance_floor(problem.rho) * (1 - 1e-3)\n",
        ("tests/planning/test_rho_edges.py",),
    ),
    Mutant(
        "exact_floor_loose",
        "eq. (9) in the exact method",
        "planning/exact/method.py",
        "        return clearance_floor(self.rho)\n",
        "        return clearance_floor(self.rho) * (1 - 1e-3)\n",
        ("tests/planning/test_rho_edges.py",),
    ),
    Mutant(
        "tolerance_loose",
        "the one tolerance",
        "planning/tolerance.py",
        "return rho * (1.0 - RHO_RTOL)",
        "return rho * (1.0 - 1e-3)",
        ("tests/planning/test_rho_edges.py", "tests/planning/test_planner.py"),
    ),
    Mutant(
        "bug1_closest_never_updated",
        "Bug1",
        "mission/strategies/bug1.py",
        "if d is None or walk.closest_distance_m < d:",
        "if False:",
        ("tests/mission/test_proof_edges.py",),
    ),
    Mutant(
        "energy_no_way_home",
        "energy (paper step 4)",
        "mission/energy.py",
        "needed = energy_per_m * ((leg_m + home_m) * (1 + overhead) + flights * per_flight_m)",
        "needed = energy_per_m * (leg_m * (1 + overhead) + flights * per_flight_m)",
        ("tests/mission/test_flight.py", "tests/pipeline/test_mission.py"),
    ),
    Mutant(
        "interest_points_nearer",
        "eq. (13)",
        "planning/interest_points/points.py",
        "ru, rn = rho * u, rho * n",
        "ru, rn = 0.9 * rho * u, 0.9 * rho * n",
        ("tests/planning/test_interest_points.py", "tests/planning/test_planner.py"),
    ),
    Mutant(
        "frame_scale_ignored",
        "clearance on a real map",
        "mapping/geodesy.py",
        "    return scale_bound(max(abs(x) for x, _ in xy)) / K_UTM_MIN",
        "    return 1.0",
        ("tests/mapping/test_geodesy.py",),
    ),
    Mutant(
        "frame_scale_no_utm",
        "clearance on a real map",
        "mapping/geodesy.py",
        "    return scale_bound(max(abs(x) for x, _ in xy)) / K_UTM_MIN",
        "    return scale_bound(max(abs(x) for x, _ in xy))",
        ("tests/mapping/test_geodesy.py",),
    ),
    Mutant(
        "ground_text_not_divided",
        "clearance on a real map",
        "pipeline/commands/plan_output.py",
        'return f"{ground_clearance(clearance_m, extra):.{digits}f} m',
        'return f"{clearance_m:.{digits}f} m',
        ("tests/mapping/test_geodesy.py",),
    ),
    Mutant(
        "log_not_exclusive",
        "no log lost",
        "pipeline/files.py",
        "_EXCLUSIVE = os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW",
        "_EXCLUSIVE = os.O_WRONLY | os.O_CREAT | os.O_TRUNC",
        ("tests/pipeline/test_exclusive_outputs.py",),
    ),
    Mutant(
        "output_may_be_an_input",
        "no input overwritten",
        "pipeline/files.py",
        "if source is not None and _one_file(p, Path(source)):",
        "if source is not None and p == Path(source):",
        ("tests/pipeline/test_output_files.py",),
    ),
    Mutant(
        "export_clobbers_a_file_that_appeared",
        "no output lost",
        "pipeline/files.py",
        "_move_into_place(partial, target, replace=self._existed[flag])",
        "_move_into_place(partial, target, replace=True)",
        ("tests/pipeline/test_output_files.py",),
    ),
    Mutant(
        "log_sequence_gap_ignored",
        "damaged logs found",
        "pipeline/log/mcap_log.py",
        "if ours and record.sequence != len(out.messages) + 1:",
        "if ours and record.sequence < len(out.messages) + 1:",
        ("tests/pipeline/test_damaged_logs.py",),
    ),
    Mutant(
        "force_over_a_busy_log",
        "no log lost",
        "pipeline/files.py",
        "    if _busy(wanted):",
        "    if False:",
        ("tests/pipeline/test_exclusive_outputs.py",),
    ),
    Mutant(
        "roof_by_rgb_alone",
        "evidence of walls",
        "perception/segment.py",
        "ROOF_CHROMA = 0.09",
        "ROOF_CHROMA = 9.0",
        ("tests/perception/test_perception.py",),
    ),
    Mutant(
        "replay_tolerance_loose",
        "replay",
        "pipeline/log/replay.py",
        "FLOAT_RTOL = 1e-9",
        "FLOAT_RTOL = 1e-2",
        ("tests/pipeline/test_replay_tamper.py",),
    ),
    Mutant(
        "replay_fly_never_compared",
        "replay",
        "pipeline/log/replay.py",
        '        d = difference(got, recorded["data"])\n',
        '        d = 0.0 if name == "fly" else difference(got, recorded["data"])\n',
        ("tests/pipeline/test_replay_tamper.py",),
    ),
    Mutant(
        "log_not_flushed_per_message",
        "the log writer",
        "pipeline/log/mcap_log.py",
        "json.dumps(message).encode(), now, self._sequence)\n        self._file.flush()\n",
        "json.dumps(message).encode(), now, self._sequence)\n",
        ("tests/pipeline/test_replay_tamper.py",),
    ),
    Mutant(
        "replay_last_stage_alphabetical",
        "replay",
        "pipeline/log/replay.py",
        "last = next(reversed(inputs)) if inputs else None",
        "last = max(inputs) if inputs else None",
        ("tests/pipeline/test_replay_tamper.py",),
    ),
    Mutant(
        "log_cut_magic_is_complete",
        "damaged logs",
        "pipeline/log/mcap_log.py",
        "out.complete = short <= 0",
        "out.complete = True",
        ("tests/pipeline/test_damaged_logs.py",),
    ),
    Mutant(
        "label_margin_zero",
        "the scene oracle",
        "mapping/scenes/labels.py",
        "    m = (g + scenario.rho * t) / (1 - t)\n",
        "    m = 0.0 * (g + scenario.rho * t) / (1 - t)\n",
        ("tests/mapping/test_scene_families.py",),
    ),
    Mutant(
        "eq13_at_40_degrees",
        "the planner's graph",
        "planning/interest_points/points.py",
        "    ru, rn = rho * u, rho * n",
        "    ru, rn = rho * 1.0833 * u, rho * 0.9091 * n",
        ("tests/planning/test_planner.py",),
    ),
    Mutant(
        "bug1_nearest_contour",
        "Bug1 on real walls",
        "mission/strategies/bug1.py",
        "    if evidence is None:\n        return min(",
        "    if True:\n        return min(",
        ("tests/mission/test_navigation.py",),
    ),
    Mutant(
        "bug1_lap_only_at_the_hit_point",
        "Bug1 on real walls",
        "mission/strategies/bug1.py",
        "    round_once = gone >= LAP_LENGTH_FACTOR * length",
        "    round_once = gone < 0",
        ("tests/mission/test_navigation.py",),
    ),
    Mutant(
        "free_space_unresolved_without_proof",
        "no-path proof",
        "mission/navigation.py",
        "            if proof.separated:  # the raster",
        "            if False:  # the raster",
        ("tests/mission/test_family_missions.py",),
    ),
    Mutant(
        "tour_never_defers",
        "tours",
        "mission/mission_loop.py",
        "            and self.current not in self.deferred\n        )",
        "            and False\n        )",
        ("tests/mission/test_family_missions.py",),
    ),
    Mutant(
        "near_target_never_approached",
        "destinations near walls",
        "mission/navigation.py",
        "    if q.distance(target) > situation.rho:\n        return None",
        "    if True:\n        return None",
        ("tests/mission/test_navigation.py",),
    ),
    Mutant(
        "astar_heuristic_inflated",
        "the heuristic",
        "planning/search/lazy_search.py",
        "h[v] = shadow_distance(pts[v, 0], pts[v, 1], gx, gy, shadows) * inv_speed",
        "h[v] = shadow_distance(pts[v, 0], pts[v, 1], gx, gy, shadows) * inv_speed * 1.5",
        ("tests/planning/test_planner.py",),
    ),
    Mutant(
        "held_karp_first_leg_free",
        "Held-Karp",
        "planning/tours/tour_order.py",
        "best[1 << j, j] = d[0, j + 1]",
        "best[1 << j, j] = 0.0 * d[0, j + 1]",
        ("tests/planning/test_tour_order.py",),
    ),
    Mutant(
        "evidence_without_heading",
        "perception margins",
        "perception/evidence.py",
        "r_far * (pixel + sigma_az)",
        "r_far * pixel",
        ("tests/perception/test_perception.py",),
    ),
    Mutant(
        "free_region_without_gnss_erosion",
        "perception margins",
        "perception/extract.py",
        "free = star.buffer(-gnss,",
        "free = star.buffer(-0.0 * gnss,",
        ("tests/perception/test_perception.py", "tests/perception/test_extract_steps.py"),
    ),
    Mutant(
        "free_region_without_heading_window",
        "perception margins",
        "perception/extract.py",
        "ranges = heading_window(ranges, heading_bins(3 * settings.heading_sigma_deg, fine_deg))",
        "ranges = heading_window(ranges, heading_bins(0.0, fine_deg))",
        ("tests/perception/test_perception.py", "tests/perception/test_extract_steps.py"),
    ),
    Mutant(
        "arrival_20_times_looser",
        "arrival",
        "mission/mission_loop.py",
        "return REACHED_M + 3 * scenario.noise.gnss_sigma_m",
        "return 20 * (REACHED_M + 3 * scenario.noise.gnss_sigma_m)",
        ("tests/pipeline/test_mission.py",),
    ),
    Mutant(
        "input_size_unchecked",
        "input validation",
        "pipeline/files.py",
        "if st.st_size > MAX_INPUT_BYTES:",
        "if False:",
        ("tests/pipeline/test_faults.py::test_an_input_over_the_size_limit_is_refused_before_it_is_read",),
    ),
    Mutant(
        "fifo_input_read",
        "input validation",
        "pipeline/files.py",
        "if not stat.S_ISREG(st.st_mode):",
        "if False:",
        ("tests/pipeline/test_faults.py::test_inputs_that_are_not_regular_files_are_refused_by_name",),
    ),
    Mutant(
        "courtyard_roofed",
        "real towns",
        "perception/synthetic.py",
        "            roof += [hole, hole[:1], ring[:1]]",
        "            pass",
        ("tests/perception/test_perception.py::test_a_courtyard_is_open_ground_walled_in",),
    ),
    Mutant(
        "courtyard_walls_unseen",
        "real towns",
        "perception/synthetic.py",
        "        for wall_ring in (ring, *b.holes()):",
        "        for wall_ring in (ring,):",
        ("tests/perception/test_perception.py::test_a_courtyard_is_open_ground_walled_in",),
    ),
    Mutant(
        "truth_near_leg_no_margin",
        "real towns",
        "mapping/world.py",
        "distance=float(nearest[0]) + float(margin))",
        "distance=float(nearest[0]))",
        ("tests/mapping/test_town.py",),
    ),
    Mutant(
        "town_part_loses_ids",
        "real towns",
        "mapping/world.py",
        "        return World(tuple(self.buildings[k] for k in keep), tuple(int(i) for i in ids))",
        "        return World(tuple(self.buildings[k] for k in keep))",
        ("tests/mapping/test_town.py",),
    ),
    Mutant(
        "feet_as_metres",
        "real towns",
        "mapping/town.py",
        'return number * FEET_M if unit in ("ft", "feet", "foot", "\'") else number',
        "return number",
        ("tests/mapping/test_town.py",),
    ),
    Mutant(
        "levels_ignored",
        "real towns",
        "mapping/town.py",
        "    for tags, per_unit in ((HEIGHT_TAGS, 1.0), (LEVEL_TAGS, storey_height_m)):",
        "    for tags, per_unit in ((HEIGHT_TAGS, 1.0),):",
        ("tests/mapping/test_town.py",),
    ),
    Mutant(
        "absurd_height_accepted",
        "real towns",
        "mapping/town.py",
        "            if not 0 < height <= MAX_HEIGHT_M:",
        "            if not 0 < height:",
        (
            "tests/mapping/test_town.py",
            "tests/pipeline/test_real_town.py::test_a_malformed_height_exits_2_naming_the_feature_and_the_tag",
        ),
    ),
    Mutant(
        "start_in_footprint_unnamed",
        "real towns",
        "pipeline/town_scenario.py",
        "        if inside is not None:",
        "        if False:",
        ("tests/pipeline/test_real_town.py::test_bad_places_and_settings_exit_2_naming_them",),
    ),
    Mutant(
        "bug1_stale_closest_point",
        "navigation",
        "mission/navigation.py",
        "    if region.is_empty or region.covers(p):\n        return point",
        "    if True:\n        return point",
        (
            "tests/mission/test_navigation.py::test_bug1_goes_back_only_to_a_point_the_map_as_now_known_leaves_rho_from_walls",
        ),
    ),
    Mutant(
        "pruning_bound_1pct_eager",
        "pruning",
        "planning/search/lazy_search.py",
        "return d > effective_bound(bound, (fast_atan2(dy, dx) + math.pi) * per_rad, edge_subs)",
        "return d > 0.99 * effective_bound(bound, (fast_atan2(dy, dx) + math.pi) * per_rad, edge_subs)",
        ("tests/planning/test_planner.py", "tests/planning/test_visibility_bound.py"),
    ),
    Mutant(
        "exact_discs_thinner",
        "the exact arcs and tangents",
        "planning/exact/method.py",
        "        r = float(problem.rho)\n",
        "        r = float(problem.rho) * 0.999\n",
        ("tests/planning/test_exact.py", "tests/planning/test_tangent_search.py"),
    ),
    Mutant(
        "energy_per_m_discounted",
        "energy (paper step 4)",
        "mission/energy.py",
        "    needed = energy_per_m * ((leg_m + home_m) * (1 + overhead) + flights * per_flight_m)",
        "    needed = 0.9 * energy_per_m * ((leg_m + home_m) * (1 + overhead) + flights * per_flight_m)",
        ("tests/mission/test_navigation.py", "tests/mission/test_tour.py"),
    ),
    Mutant(
        "bug1_hull_cells_too_large",
        "Bug1's walls",
        "mission/strategies/bug1.py",
        "np.floor(points / hull_cell_m(keep_m))",
        "np.floor(points / (2.0 * hull_cell_m(keep_m)))",
        ("tests/mission/test_bug1_walls.py",),
    ),
    Mutant(
        "optimistic_raster_one_disk_per_cell",
        "free-space raster",
        "mission/strategies/free_space.py",
        "    for cx, cy, r in np.unique(disks, axis=0).tolist():",
        "    for cx, cy, r in disks[np.unique(disks[:, :2], axis=0, return_index=True)[1]].tolist():",
        ("tests/mission/test_fast_paths.py",),
    ),
    Mutant(
        "ground_wedges_skip_one_bin_too_many",
        "perception fast path",
        "perception/extract.py",
        "                        nxt[b - base] = b - base + 1",
        "                        nxt[b - base] = min(b - base + 2, span)",
        ("tests/perception/test_extract_steps.py",),
    ),
    Mutant(
        "look_aims_at_a_wall_point_not_the_gate_centre",
        "look before giving up",
        "mission/strategies/free_space.py",
        "    middle = (left + right) / 2\n",
        "    middle = left\n",
        ("tests/mission/test_look_throat.py",),
    ),
    Mutant(
        "look_again_from_no_nearer_pose",
        "look before giving up",
        "mission/navigation.py",
        "    nearer = not earlier or d <= min(seen[2] if len(seen) > 2 else 0.0 for seen in earlier) - step",
        "    nearer = not earlier or d <= min(seen[2] if len(seen) > 2 else 0.0 for seen in earlier) + step",
        ("tests/mission/test_navigation.py",),
    ),
    Mutant(
        "look_again_without_more_certified",
        "look before giving up",
        "mission/navigation.py",
        "    return _certified_round(situation, last[:2]) >= last[3] + gain",
        "    return True",
        ("tests/mission/test_navigation.py",),
    ),
    Mutant(
        "evidence_range_drawn_past_its_spokes",
        "evidence range",
        "perception/evidence.py",
        "    free = shorter * np.maximum(0.0, 1.0 - corner_depth_share(alpha))",
        "    free = shorter * 1.01",
        ("tests/perception/test_perception.py",),
    ),
    Mutant(
        "evidence_range_from_the_facade_row",
        "evidence range",
        "perception/evidence.py",
        "    r_near = np.minimum(free_along(position, yaw, camera, c, g, az_far), r_far)",
        "    r_near = np.minimum(free_along(position, yaw, camera, c, g - 1, az_far), r_far)",
        ("tests/perception/test_perception.py",),
    ),
    Mutant(
        "flight_track_thinned_past_its_closest_approach",
        "flight report",
        "mission/flight.py",
        "            kept = np.union1d(kept, [gap.closest_sample])",
        "            pass",
        ("tests/mission/test_flight.py",),
    ),
    Mutant(
        "flight_gnss_error_not_carried_to_the_next_capture",
        "pose model",
        "mission/mission_loop.py",
        "            self._gnss = (report.gnss_error_end, self.clock_s)\n",
        "            pass\n",
        ("tests/pipeline/test_mission.py",),
    ),
    Mutant(
        "flight_gnss_start_ignored",
        "pose model",
        "mission/flight.py",
        "        noise[0] = np.asarray(start, dtype=float) / sigma\n",
        "        pass  # the start ignored\n",
        ("tests/mission/test_flight.py",),
    ),
    Mutant(
        "view_proof_target_without_the_turn",
        "no-path proof",
        "mission/no_path.py",
        "    proof = prove_no_path(ev, position, target, rho, shift_m + reach * turn_rad)",
        "    proof = prove_no_path(ev, position, target, rho, shift_m)",
        ("tests/mission/test_view_proof.py",),
    ),
    Mutant(
        "view_proof_radii_without_their_own_error",
        "no-path proof",
        "mission/no_path.py",
        "    ev[:, 2] = less_pose_share(ev, position, shift_m, turn_rad)",
        "    ev[:, 2] = less_pose_share(ev, position, shift_m, 2 * turn_rad)",
        ("tests/mission/test_view_proof.py",),
    ),
    Mutant(
        "view_and_map_proof_map_not_shrunk",
        "no-path proof",
        "mission/no_path.py",
        "        shrunk[:, 2] += d\n",
        "        shrunk[:, 2] += 0.0 * d\n",
        ("tests/mission/test_view_proof.py",),
    ),
    Mutant(
        "view_and_map_proof_reach_without_the_turn",
        "no-path proof",
        "mission/no_path.py",
        "        return corner, cell.half_rad * (support + corner + blend), support + corner + blend",
        "        return corner, 0.0, support + corner + blend",
        ("tests/mission/test_view_proof.py",),
    ),
    Mutant(
        "view_and_map_proof_map_whole_within_the_blend",
        "no-path proof",
        "mission/no_path.py",
        "    fixed = (forbidden_region(ev, rho) if forbidden is None else forbidden).difference(blend)",
        "    fixed = forbidden_region(ev, rho) if forbidden is None else forbidden",
        ("tests/mission/test_view_proof.py",),
    ),
    Mutant(
        "view_and_map_proof_target_without_its_disk",
        "no-path proof",
        "mission/no_path.py",
        "        aim = _disk(target, moved_by(target, d))",
        "        aim = _disk(target, 0.0)",
        ("tests/mission/test_view_proof.py",),
    ),
    Mutant(
        "view_and_map_proof_blend_edge_halved",
        "no-path proof",
        "mission/no_path.py",
        "    outer = reach(_Cell(0.0, 0.0, shift_m, 0.0, turn_rad))[2] + shift_m * math.sqrt(2)",
        "    outer = 0.5 * reach(_Cell(0.0, 0.0, shift_m, 0.0, turn_rad))[2]",
        ("tests/mission/test_view_proof.py",),
    ),
    Mutant(
        "signal_not_deferred_in_a_stage",
        "signals",
        "pipeline/signals.py",
        "    return _deferring[0] > 0 and len(_pending) == 1",
        "    return False",
        ("tests/pipeline/test_faults.py",),
    ),
    Mutant(
        "registration_bound_signed",
        "registration bound",
        "mission/registration.py",
        "    sens = np.abs(a)",
        "    sens = a",
        ("tests/mission/test_registration.py",),
    ),
    Mutant(
        "registration_bound_without_the_turn",
        "registration bound",
        "mission/registration.py",
        "        float(shift + bounds[2] * reach_m),",
        "        float(shift),",
        ("tests/mission/test_registration.py",),
    ),
    Mutant(
        "registration_turn_linearised_without_the_prior",
        "registration bound",
        "mission/registration.py",
        "    phi = turn_prior_rad + abs(x[2])\n",
        "    phi = 0.0\n",
        ("tests/pipeline/test_bench_registration.py", "tests/mission/test_registration.py"),
    ),
    Mutant(
        "registration_matches_a_corner",
        "registration bound",
        "mission/registration.py",
        "        ok &= second > gate_m + AMBIGUITY_M",
        "        ok &= second > 0.0",
        ("tests/mission/test_registration.py",),
    ),
    Mutant(
        "look_again_from_afar",
        "look before giving up",
        "mission/navigation.py",
        "    if d > situation.rho:\n        return None",
        "    if False:\n        return None",
        ("tests/mission/test_navigation.py",),
    ),
    Mutant(
        "first_look_in_a_gates_mouth_refused",
        "look before giving up",
        "mission/navigation.py",
        "    return look if not earlier or _looked_again(situation, earlier) else None",
        "    return look if earlier and _looked_again(situation, earlier) else None",
        ("tests/mission/test_navigation.py",),
    ),
    Mutant(
        "look_again_never_from_where_it_stands",
        "look before giving up",
        "mission/navigation.py",
        "    return look if not earlier or _looked_again(situation, earlier) else None",
        "    return None",
        ("tests/mission/test_navigation.py", "tests/mission/test_family_missions.py"),
    ),
    Mutant(
        "no_look_at_a_way_the_proof_leaves_open",
        "look before giving up",
        "mission/navigation.py",
        "                look = _look_pose(situation, region, centre)",
        "                look = None",
        ("tests/mission/test_family_missions.py",),
    ),
    Mutant(
        "ctrl_c_not_remembered",
        "signals",
        "pipeline/signals.py",
        "    _pending.append(KeyboardInterrupt)\n",
        "",
        ("tests/pipeline/test_faults.py",),
    ),
    Mutant(
        "place_named_at_the_give_up_centre",
        "unresolved names its places",
        "mission/navigation.py",
        "    if section is None:\n"
        "        return describe_place(known.evidence, known.free, zone, situation.rho, keep_m)",
        "    if True:\n        return describe_place(known.evidence, known.free, zone, situation.rho, keep_m)",
        ("tests/mission/test_family_missions.py",),
    ),
    Mutant(
        "place_needs_no_more_than_two_keeps",
        "unresolved names its places",
        "mission/strategies/free_space.py",
        "    return section.width - certified_m + 2 * rho * MARGIN\n",
        "    return 2 * rho * MARGIN\n",
        ("tests/mission/test_place_description.py",),
    ),
    Mutant(
        "place_certified_counts_every_stretch",
        "unresolved names its places",
        "mission/strategies/free_space.py",
        "    return max((float(shapely.length(p)) for p in parts), default=0.0)\n",
        "    return float(sum(shapely.length(p) for p in parts))\n",
        ("tests/mission/test_place_description.py",),
    ),
    Mutant(
        "throat_spread_one_side_twice",
        "unresolved names its places",
        "mission/strategies/free_space.py",
        "    spread = float(box[sides[0], 2] + box[sides[1], 2])\n",
        "    spread = float(2 * box[sides[0], 2])\n",
        ("tests/mission/test_look_throat.py",),
    ),
    Mutant(
        "energy_check_allows_nothing_for_the_flights",
        "energy",
        "mission/mission_loop.py",
        "            self.summary.energy_left_j, leg_m, home_m, sc.energy_per_m, FLIGHT_OVERHEAD, 2 * self.margin_m()",
        "            self.summary.energy_left_j, leg_m, home_m, sc.energy_per_m, 0.0, 0.0",
        (
            "tests/pipeline/test_mission.py::test_a_battery_that_passes_a_check_by_one_joule_on_the_plan_still_brings_the_uav_home",
        ),
    ),
    Mutant(
        "home_planned_only_to_the_start",
        "energy",
        "mission/mission_loop.py",
        "        anchors += [(k, self.route[k]) for k in range(1, len(self.route))]\n",
        "",
        ("tests/mission/test_way_home.py",),
    ),
    Mutant(
        "home_from_the_fix_without_an_escape",
        "energy",
        "mission/mission_loop.py",
        "        frm, lead = self.start_point()\n        return self.way_home_m(frm, 0.0, lead)\n",
        "        return self.way_home_m(self.fix, 0.0)\n",
        ("tests/mission/test_way_home.py",),
    ),
    Mutant(
        "leave_point_progress_by_distance_only",
        "free-space progress",
        "mission/navigation.py",
        "    return along >= step or not region.covers(shapely.Point(situation.position))\n",
        "    return True\n",
        ("tests/mission/test_navigation.py",),
    ),
    Mutant(
        "nearest_point_hops_without_limit",
        "destinations near walls",
        "mission/navigation.py",
        "    return situation.state.hops < MAX_HOPS and math.dist(point, situation.target) <= arrive < short\n",
        "    return math.dist(point, situation.target) <= arrive < short\n",
        ("tests/mission/test_navigation.py",),
    ),
    Mutant(
        "gauss_markov_tau_doubled",
        "pose model",
        "mission/pose.py",
        "    a_g = math.exp(-max(gnss_s, 0.0) / taus_s[0])",
        "    a_g = math.exp(-max(gnss_s, 0.0) / (2.0 * taus_s[0]))",
        ("tests/mission/test_pose.py",),
    ),
    Mutant(
        "extractor_corner_allowance_dropped",
        "perception margins",
        "perception/extract.py",
        "    wedge = nearest * np.maximum(0.0, 1.0 - depth)",
        "    wedge = nearest",
        ("tests/perception",),
    ),
)


def run(mutant: Mutant, timeout_s: float) -> tuple[str, float, str]:
    """Plant ``mutant``, run its tests, restore the file: ``caught``, ``survived`` or ``stale``,
    the seconds it took, and pytest's last line (which test failed, and how)."""
    path = ROOT / mutant.path
    original = path.read_text()
    if original.count(mutant.old) != 1:
        return "stale", 0.0, ""
    t0 = time.perf_counter()
    try:
        path.write_text(original.replace(mutant.old, mutant.new))
        try:
            out = subprocess.run(
                [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *mutant.tests],
                cwd=ROOT,
                capture_output=True,
                text=True,
                timeout=timeout_s,
            )
            verdict = "survived" if out.returncode == 0 else "caught"
            lines = [ln for ln in out.stdout.splitlines() if ln.startswith(("FAILED", "ERROR"))]
            last = (lines or out.stdout.strip().splitlines()[-1:] or [""])[0]
        except subprocess.TimeoutExpired:
            verdict, last = "caught", "timed out"  # a hang is a failure the suite would see
    finally:
        path.write_text(original)
    return verdict, time.perf_counter() - t0, last


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", help="comma-separated mutant names")
    parser.add_argument("--list", action="store_true", help="list the mutants and exit")
    parser.add_argument("--timeout", type=float, default=900.0, help="seconds per mutant's tests")
    args = parser.parse_args(argv)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # a kill still puts the file back (finally)
    chosen = [m for m in MUTANTS if not args.only or m.name in args.only.split(",")]
    if args.list:
        for m in chosen:
            print(f"{m.name:<30} {m.kind:<28} {m.path}")
        return 0
    counts = {"caught": 0, "survived": 0, "stale": 0}
    for m in chosen:
        verdict, seconds, last = run(m, args.timeout)
        counts[verdict] += 1
        print(f"{verdict:<9} {m.name:<30} {m.kind:<28} {seconds:6.0f} s  {last[:110]}", flush=True)
    print(f"{counts['caught']} caught, {counts['survived']} survived, {counts['stale']} stale of {len(chosen)}")
    return 0 if counts["survived"] == counts["stale"] == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
