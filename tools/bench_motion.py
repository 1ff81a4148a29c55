#!/usr/bin/env python3
"""Motion benchmarks: prints figures (not a timed test).

    .venv/bin/python tools/bench_motion.py

1. planning time per motion against its execution time (ruckig, toppra);
2. trajectory duration against ruckig's time-optimal duration (joint limits only) and the
   tool-speed bound (path length / 1 m/s) of the same move;
3. simulation steps per second against real time.
"""

from __future__ import annotations

import time

import numpy as np

from knowledge.model import load_model
from skills.cell import SIM_RATE_HZ, Cell
from skills.motion import HOME_Q, check, plan_path, plan_point_to_point, time_optimal_duration


def main() -> None:
    rng = np.random.default_rng(0)
    with Cell(load_model("heater"), rng) as cell:
        kin, limits = cell.kin, cell.limits
        q_home = np.array(HOME_Q)
        pick = cell.ik_world(cell.tcp_target(np.array(cell.location_position("table")) + [0.0, 0.0, 0.12]), q_home)
        place = cell.ik_world(cell.tcp_target(np.array(cell.location_position("fixture")) + [0.0, 0.0, 0.12]), pick)
        p_pick = kin.tcp_positions(pick[None])[0]
        p_place = kin.tcp_positions(place[None])[0]
        print(f"pick-to-place move: {np.linalg.norm(p_place - p_pick):.3f} m between TCP points")

        print("\n1. planning time against execution time")
        for name, plan in (
            ("ruckig point-to-point", lambda: plan_point_to_point(pick, place, limits, kin)),
            ("toppra 3 waypoints", lambda: plan_path([pick, (pick + place) / 2 + [0, -0.3, 0, 0, 0, 0], place], limits, kin)),
        ):
            times = []
            for _ in range(20):
                t0 = time.perf_counter()
                traj = plan()
                times.append(time.perf_counter() - t0)
            med = float(np.median(times))
            print(f"   {name:24s} plan+verify {med * 1000:7.2f} ms   executes in {traj.duration_s:6.3f} s"
                  f"   ratio {med / traj.duration_s * 100:.2f} %")

        print("\n2. duration against the time-optimal and the tool-speed bound")
        traj = plan_point_to_point(pick, place, limits, kin)
        rep = check(traj, limits, kin)
        path = np.linalg.norm(np.diff(kin.tcp_positions(traj.q), axis=0), axis=1).sum()
        t_opt = time_optimal_duration(pick, place, limits)
        print(f"   planned (1 m/s cap)        {traj.duration_s:6.3f} s   peak tool speed {rep.peak_tool_speed_mps:.3f} m/s")
        print(f"   ruckig time-optimal        {t_opt:6.3f} s   (joint limits only)")
        print(f"   tool-speed bound           {path / limits.tool_speed:6.3f} s   (TCP path {path:.3f} m at 1 m/s)")
        slow = plan_point_to_point(pick, place, limits.with_tool_speed(0.25), kin)
        print(f"   planned at 0.25 m/s        {slow.duration_s:6.3f} s   bound {path / 0.25:.3f} s")

        print("\n3. simulation speed")
        cell.reset_robot(pick, gap_m=0.05)
        n = 5000
        t0 = time.perf_counter()
        for _ in range(n):
            cell.p.stepSimulation()
        wall = time.perf_counter() - t0
        print(f"   raw stepping: {n / wall:8.0f} steps/s = {n / wall / SIM_RATE_HZ:6.1f} x real time at {SIM_RATE_HZ} Hz")
        cell.reset_robot(pick, gap_m=0.05)
        traj = plan_point_to_point(pick, place, limits, kin)
        t0 = time.perf_counter()
        r = cell.execute(traj)
        wall = time.perf_counter() - t0
        print(f"   executing with the 125 Hz controller: {r.duration_s:.3f} s sim in {wall:.3f} s wall"
              f" = {r.duration_s / wall:.1f} x real time; max tracking {r.max_tracking_error_rad * 1000:.2f} mrad,"
              f" {r.max_tool_tracking_error_m * 1000:.2f} mm")


if __name__ == "__main__":
    main()
