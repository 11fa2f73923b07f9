#!/usr/bin/python3
"""Writes the paper's rods as binary STL meshes in millimetres (scale = 0.001 in a config), axis
along x, centred on the origin: a square prism (5 x 5 x 50 mm, each face split into 2 n^2
triangles) and cylinders of 5 mm diameter and 50 mm length with N facets around (flat caps as
fans). Outward, counter-clockwise triangles.

usage: scripts/make_rod_meshes.py OUT_DIR [--facets 16,32,64,128] [--divisions 1]
"""
import argparse
import math
import os
import struct


def write_stl(path, triangles, header=b"intrude rod mesh"):
    with open(path + ".tmp", "wb") as f:
        f.write(header.ljust(80, b" "))
        f.write(struct.pack("<I", len(triangles)))
        for a, b, c in triangles:
            u = [b[i] - a[i] for i in range(3)]
            v = [c[i] - a[i] for i in range(3)]
            n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
            ln = math.sqrt(sum(x * x for x in n)) or 1.0
            f.write(struct.pack("<3f", *[x / ln for x in n]))
            for p in (a, b, c):
                f.write(struct.pack("<3f", *p))
            f.write(b"\0\0")
    os.replace(path + ".tmp", path)


def box(hx, hy, hz, n):
    tris = []
    # Each face: axis k, side s; two in-plane axes (i, j) with i x j = s e_k.
    for k in range(3):
        for s in (-1, 1):
            i, j = (k + 1) % 3, (k + 2) % 3
            if s < 0:
                i, j = j, i
            h = (hx, hy, hz)
            for a in range(n):
                for b in range(n):
                    def p(ua, ub):
                        q = [0.0, 0.0, 0.0]
                        q[k] = s * h[k]
                        q[i] = -h[i] + 2 * h[i] * ua / n
                        q[j] = -h[j] + 2 * h[j] * ub / n
                        return tuple(q)
                    tris.append((p(a, b), p(a + 1, b), p(a + 1, b + 1)))
                    tris.append((p(a, b), p(a + 1, b + 1), p(a, b + 1)))
    return tris


def cylinder(r, hl, n):
    ring = [(r * math.cos(2 * math.pi * k / n), r * math.sin(2 * math.pi * k / n)) for k in range(n)]
    tris = []
    for k in range(n):
        (y0, z0), (y1, z1) = ring[k], ring[(k + 1) % n]
        a, b = (-hl, y0, z0), (-hl, y1, z1)
        c, d = (hl, y1, z1), (hl, y0, z0)
        tris += [(a, b, c), (a, c, d)]
        tris.append(((-hl, 0.0, 0.0), b, a))  # cap at -x, facing -x
        tris.append(((hl, 0.0, 0.0), d, c))  # cap at +x
    return tris


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--facets", default="16,32,64,128")
    ap.add_argument("--divisions", type=int, default=1)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    write_stl(os.path.join(a.out, "square_rod.stl"), box(25.0, 2.5, 2.5, a.divisions))
    for n in (int(x) for x in a.facets.split(",")):
        write_stl(os.path.join(a.out, f"cylinder_rod_{n}.stl"), cylinder(2.5, 25.0, n))


if __name__ == "__main__":
    main()
