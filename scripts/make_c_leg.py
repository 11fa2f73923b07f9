#!/usr/bin/python3
"""Writes a C-shaped leg (as on RHex-like robots) as a closed binary STL in millimetres: a half
ring in the x-z plane from the hip at the origin, forward (+x) and down to (0, 0, -2R), of
rectangular cross-section (thickness t in the ring's plane, width w along y), swept in n segments,
with flat end caps; outward, counter-clockwise triangles.

usage: scripts/make_c_leg.py OUT.stl [--radius 20] [--thickness 4] [--width 10] [--segments 48]
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_rod_meshes import write_stl  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--radius", type=float, default=20.0)
    ap.add_argument("--thickness", type=float, default=4.0)
    ap.add_argument("--width", type=float, default=10.0)
    ap.add_argument("--segments", type=int, default=48)
    a = ap.parse_args()
    R, t, w, n = a.radius, a.thickness, a.width, a.segments
    # Section k at angle th = pi k / n about the ring's centre (0, 0, -R); corners in order
    # (inner, -y), (outer, -y), (outer, +y), (inner, +y).
    sections = []
    for k in range(n + 1):
        th = math.pi * k / n
        ex, ez = math.sin(th), math.cos(th)  # radial direction from the centre
        pts = []
        for rr, y in ((R - t / 2, -w / 2), (R + t / 2, -w / 2), (R + t / 2, w / 2), (R - t / 2, w / 2)):
            pts.append((rr * ex, y, -R + rr * ez))
        sections.append(pts)
    tris = []
    for k in range(n):
        s0, s1 = sections[k], sections[k + 1]
        for j in range(4):
            j1 = (j + 1) % 4
            tris.append((s0[j], s0[j1], s1[j1]))
            tris.append((s0[j], s1[j1], s1[j]))
    first, last = sections[0], sections[-1]
    tris += [(first[0], first[2], first[1]), (first[0], first[3], first[2])]
    tris += [(last[0], last[1], last[2]), (last[0], last[2], last[3])]
    write_stl(a.out, tris, b"intrude C leg")


if __name__ == "__main__":
    main()
