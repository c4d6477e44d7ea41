#!/usr/bin/python3
"""A design made outside uavsec: fly to S, circle it, fly on; constant powers.

    /usr/bin/python3 analysis/examples/circle_design.py --t_s 100 --out circle.csv

The heuristic is the one a researcher might try first, computed here with numpy alone (not by
uavsec's planner): fly straight from q0 to the point of the q0-qF line nearest the source S (at
the origin), circle S at `radius_m` for the time left, and fly straight on to qF. The source and
the jammer transmit at their mean powers throughout. The paper's scenario (data/scenarios/paper.ini)
is the default; the file is written by uavsec_analysis.designs.write_design (CSV, or HDF5 for any
other extension), for `uavsec design import`.
"""
import argparse
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from uavsec_analysis.designs import write_design  # noqa: E402


def circle_design(t_s=100.0, dt_s=0.5, q0=(50.0, -800.0), qf=(50.0, 800.0), v_max_mps=40.0,
                  radius_m=50.0, circle_speed_mps=18.0, p_s_w=0.1, p_u_w=0.01):
    """q (N+1 x 2, m), p_s and p_u (N, W) of the fly-circle-fly heuristic."""
    n = int(round(t_s / dt_s))
    q0, qf = np.array(q0), np.array(qf)
    # The turning point: the point of the line q0-qF nearest S, moved out to the circle.
    direction = (qf - q0) / np.linalg.norm(qf - q0)
    nearest = q0 - np.dot(q0, direction) * direction
    start = nearest / np.linalg.norm(nearest) * radius_m if np.linalg.norm(nearest) > 0 else \
        np.array([radius_m, 0.0])
    # Straight legs at 85% of the speed limit, whole slots each.
    leg_in = math.ceil(np.linalg.norm(start - q0) / (0.85 * v_max_mps * dt_s))
    leg_out = math.ceil(np.linalg.norm(qf - start) / (0.85 * v_max_mps * dt_s))
    circle = n - leg_in - leg_out
    if circle < 1:
        raise ValueError(f"t_s = {t_s} s leaves no time to circle (legs take {leg_in + leg_out} slots)")
    loops = max(1, round(circle * dt_s * circle_speed_mps / (2 * math.pi * radius_m)))
    phase = math.atan2(start[1], start[0])
    angles = phase + 2 * math.pi * loops * np.arange(circle + 1) / circle
    q = np.vstack([
        q0 + np.outer(np.arange(leg_in) / leg_in, start - q0),
        radius_m * np.column_stack([np.cos(angles), np.sin(angles)]),
        start + np.outer(np.arange(1, leg_out + 1) / leg_out, qf - start),
    ])
    q[0], q[-1] = q0, qf
    return q, np.full(n, p_s_w), np.full(n, p_u_w)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t_s", type=float, default=100.0, help="flight time T (s)")
    parser.add_argument("--radius_m", type=float, default=50.0, help="circle radius around S (m)")
    parser.add_argument("--out", required=True, help="design file to write (.csv, or HDF5)")
    args = parser.parse_args()
    q, p_s, p_u = circle_design(t_s=args.t_s, radius_m=args.radius_m)
    write_design(args.out, q, p_s, p_u)
    print(f"circle_design: T = {args.t_s:g} s, {len(p_s)} slots -> {args.out}")


if __name__ == "__main__":
    main()
