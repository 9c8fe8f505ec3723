#!/usr/bin/python3
"""Quad surfaces of CAD-like genus-0 parts whose chords are simple, made by Gmsh, for hexcycle's tests.

Usage:
  /usr/bin/python3 tools/gmsh_hex_parts.py [OUT_DIR] [--part NAME ...] [--size H]

Each part is meshed by Gmsh as a *structured* hexahedral mesh: a 2D profile made of
transfinite quad patches (Mesh.RecombineAll, so every patch is a structured quad grid) is
extruded with `recombine=True` into layers of hexahedra; the boss is a second extrusion of
part of the base's top. The part's surface is the boundary of that hex mesh: every quad face
that lies in exactly one hexahedron, oriented outward. Its dual cycles (chords) are the
intersections of the structured mesh's sheets with the boundary, so they are simple, unlike
those of Gmsh's recombined free meshes. Written as OBJ (`# part ...` header, `v`, `f` lines),
default OUT_DIR tests/data/hex.

Parts (lengths in model units, H the target edge length, default 0.125):
  lbracket   L-shaped profile (two 2 x 0.6 arms) extruded by 1
  tblock     T-shaped profile (2 x 0.6 bar on a 0.6 x 1.2 stem) extruded by 0.8
  uchannel   U-shaped profile (2 x 0.5 base, two 0.5 x 1.1 legs) extruded by 1.2
  stairs     three-step staircase profile (steps 1 wide, 0.5 high) extruded by 1
  curved     bracket: quarter ring (radii 0.8 and 1.4) with a straight leg at each end, extruded by 0.6
  boss       2.4 x 2.4 x 0.6 block with a cylindrical boss (radius 0.6, height 0.5) made as an
             O-grid disk extruded from the block's top
  flange     disk of radius 1 and height 0.4 with a coaxial hub (radius 0.5, height 0.6): one
             O-grid with an inner ring for the hub, extruded down, its inner part extruded up

Needs python3-gmsh (Debian), hence /usr/bin/python3.
"""

import argparse
import math
import os
import sys

import gmsh


class Profile:
    """Planar transfinite quad patches in z = 0 sharing points and curves (Gmsh geo kernel)."""

    def __init__(self, size):
        self.size = size
        self.points = {}
        self.curves = {}  # (p, q) -> tag, curve from p to q
        self.surfaces = []

    def point(self, x, y):
        key = (round(x, 9), round(y, 9))
        if key not in self.points:
            self.points[key] = gmsh.model.geo.addPoint(x, y, 0)
        return self.points[key]

    def nodes(self, length):
        return max(2, int(round(length / self.size)) + 1)

    def curve(self, a, b, centre=None, nodes=None):
        """Signed tag of the segment (or arc around centre) from point a to point b."""
        p, q = self.point(*a), self.point(*b)
        if (p, q) in self.curves:
            return self.curves[(p, q)]
        if (q, p) in self.curves:
            return -self.curves[(q, p)]
        if centre is None:
            tag = gmsh.model.geo.addLine(p, q)
            length = math.dist(a, b)
        else:
            c = self.point(*centre)
            tag = gmsh.model.geo.addCircleArc(p, c, q)
            r = math.dist(a, centre)
            ang = math.acos(max(-1.0, min(1.0, ((a[0] - centre[0]) * (b[0] - centre[0]) + (a[1] - centre[1]) * (b[1] - centre[1])) / (r * r))))
            length = r * ang
        gmsh.model.geo.mesh.setTransfiniteCurve(tag, nodes if nodes else self.nodes(length))
        self.curves[(p, q)] = tag
        return tag

    def patch(self, corners, arcs=None, nodes=None):
        """Quad patch with corners counter-clockwise; arcs[i] = centre of side i (corner i to i+1) or None;
        nodes[i] = node count of side i (None: from its length)."""
        arcs = arcs or [None] * 4
        nodes = nodes or [None] * 4
        loop = [self.curve(corners[i], corners[(i + 1) % 4], arcs[i], nodes[i]) for i in range(4)]
        cl = gmsh.model.geo.addCurveLoop(loop)
        s = gmsh.model.geo.addPlaneSurface([cl])
        gmsh.model.geo.mesh.setTransfiniteSurface(s)
        gmsh.model.geo.mesh.setRecombine(2, s)
        self.surfaces.append(s)
        return s

    def grid(self, xs, ys, cells):
        """Rectangles [xs[i], xs[i+1]] x [ys[j], ys[j+1]] for (i, j) in cells."""
        for i, j in cells:
            self.patch([(xs[i], ys[j]), (xs[i + 1], ys[j]), (xs[i + 1], ys[j + 1]), (xs[i], ys[j + 1])])


def extrude(surfaces, dz, layers):
    """Extrudes surfaces by dz in `layers` hex layers; returns the new top surfaces."""
    out = gmsh.model.geo.extrude([(2, s) for s in surfaces], 0, 0, dz, numElements=[layers], recombine=True)
    tops = []
    for k, (dim, tag) in enumerate(out):
        if dim == 3 and k > 0 and out[k - 1][0] == 2:
            tops.append(out[k - 1][1])
    return tops


def layers(height, size):
    return max(2, int(round(height / size)))


def build(name, size):
    pr = Profile(size)
    if name == "lbracket":
        pr.grid([0, 0.6, 2.0], [0, 0.6, 2.0], [(0, 0), (1, 0), (0, 1)])
        extrude(pr.surfaces, 1.0, layers(1.0, size))
    elif name == "tblock":
        pr.grid([0, 0.7, 1.3, 2.0], [0, 1.2, 1.8], [(1, 0), (0, 1), (1, 1), (2, 1)])
        extrude(pr.surfaces, 0.8, layers(0.8, size))
    elif name == "uchannel":
        pr.grid([0, 0.5, 1.5, 2.0], [0, 0.5, 1.6], [(0, 0), (1, 0), (2, 0), (0, 1), (2, 1)])
        extrude(pr.surfaces, 1.2, layers(1.2, size))
    elif name == "stairs":
        pr.grid([0, 1, 2, 3], [0, 0.5, 1.0, 1.5], [(0, 0), (1, 0), (2, 0), (1, 1), (2, 1), (2, 2)])
        extrude(pr.surfaces, 1.0, layers(1.0, size))
    elif name == "curved":
        ri, ro = 0.8, 1.4
        o = (0.0, 0.0)
        n_arc = pr.nodes(0.5 * math.pi * 0.5 * (ri + ro))  # both arcs carry the same count
        pr.patch([(ri, 0), (ro, 0), (0, ro), (0, ri)], arcs=[None, o, None, o], nodes=[None, n_arc, None, n_arc])
        pr.patch([(ri, -0.8), (ro, -0.8), (ro, 0), (ri, 0)])  # leg below the arc's start
        pr.patch([(0, ri), (0, ro), (-0.8, ro), (-0.8, ri)])  # leg beside the arc's end
        extrude(pr.surfaces, 0.6, layers(0.6, size))
    elif name == "boss":
        r, a, half = 0.6, 0.3, 1.2  # boss radius, half side of the O-grid's centre square, block half side
        d = r / math.sqrt(2)
        o = (0.0, 0.0)
        sq = [(a, a), (-a, a), (-a, -a), (a, -a)]
        circ = [(d, d), (-d, d), (-d, -d), (d, -d)]
        box = [(half, half), (-half, half), (-half, -half), (half, -half)]
        arc_nodes = pr.nodes(2 * a)  # opposite sides of every O-grid patch carry the same count
        disk = [pr.patch([(a, -a), (a, a), (-a, a), (-a, -a)], nodes=[arc_nodes] * 4)]
        for k in range(4):
            n = (k + 1) % 4
            disk.append(pr.patch([sq[k], circ[k], circ[n], sq[n]], arcs=[None, o, None, None],
                                 nodes=[None, arc_nodes, None, arc_nodes]))
        ring = []
        for k in range(4):
            n = (k + 1) % 4
            ring.append(pr.patch([circ[k], box[k], box[n], circ[n]], arcs=[None, None, None, o],
                                 nodes=[None, arc_nodes, None, arc_nodes]))
        extrude(disk + ring, -0.6, layers(0.6, size))
        extrude(disk, 0.5, layers(0.5, size))
    elif name == "flange":
        r1, r2, a = 0.5, 1.0, 0.25  # hub radius, flange radius, half side of the centre square
        o = (0.0, 0.0)
        arc_nodes = pr.nodes(2 * a)
        sq = [(a, a), (-a, a), (-a, -a), (a, -a)]
        hub = [(r1 * c, r1 * s) for c, s in [(0.5 ** 0.5, 0.5 ** 0.5), (-(0.5 ** 0.5), 0.5 ** 0.5),
                                             (-(0.5 ** 0.5), -(0.5 ** 0.5)), (0.5 ** 0.5, -(0.5 ** 0.5))]]
        rim = [(x * r2 / r1, y * r2 / r1) for x, y in hub]
        inner = [pr.patch([(a, -a), (a, a), (-a, a), (-a, -a)], nodes=[arc_nodes] * 4)]
        outer = []
        for k in range(4):
            n = (k + 1) % 4
            inner.append(pr.patch([sq[k], hub[k], hub[n], sq[n]], arcs=[None, o, None, None],
                                  nodes=[None, arc_nodes, None, arc_nodes]))
            outer.append(pr.patch([hub[k], rim[k], rim[n], hub[n]], arcs=[None, o, None, o],
                                  nodes=[None, arc_nodes, None, arc_nodes]))
        extrude(inner + outer, -0.4, layers(0.4, size))
        extrude(inner, 0.6, layers(0.6, size))
    else:
        raise SystemExit(f"unknown part '{name}' ({', '.join(PARTS)})")
    gmsh.model.geo.synchronize()


PARTS = ["lbracket", "tblock", "uchannel", "stairs", "curved", "boss", "flange"]

# Outward faces of a VTK/Gmsh hexahedron (nodes 0-3 bottom, 4-7 top).
HEX_FACES = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]


def signed_volume(p):
    """Six times the volume of the hexahedron's 6 corner tetrahedra split, sign = orientation."""
    def sub(a, b):
        return (a[0] - b[0], a[1] - b[1], a[2] - b[2])

    def det(a, b, c):
        return (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]))

    return det(sub(p[1], p[0]), sub(p[3], p[0]), sub(p[4], p[0]))


def boundary_quads():
    """Points and outward boundary quads of the current Gmsh model's hexahedra."""
    gmsh.model.mesh.removeDuplicateNodes()
    tags, coords, _ = gmsh.model.mesh.getNodes()
    pos = {int(t): (coords[3 * k], coords[3 * k + 1], coords[3 * k + 2]) for k, t in enumerate(tags)}
    etypes, _, enodes = gmsh.model.mesh.getElements(3)
    hexes = []
    for t, nodes in zip(etypes, enodes):
        if gmsh.model.mesh.getElementProperties(t)[0].startswith("Hexahedron"):
            nodes = [int(x) for x in nodes]
            hexes += [nodes[8 * k: 8 * k + 8] for k in range(len(nodes) // 8)]
        else:
            raise SystemExit(f"unexpected volume element type {t}")
    count = {}
    faces = []
    for h in hexes:
        if signed_volume([pos[v] for v in h]) < 0:
            h = h[4:] + h[:4]
        for f in HEX_FACES:
            q = tuple(h[i] for i in f)
            key = tuple(sorted(q))
            count[key] = count.get(key, 0) + 1
            faces.append((key, q))
    quads = [q for key, q in faces if count[key] == 1]
    used = sorted({v for q in quads for v in q})
    index = {v: k for k, v in enumerate(used)}
    return [pos[v] for v in used], [[index[v] for v in q] for q in quads], len(hexes)


def write_obj(path, name, size, points, quads, hexes):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(f"# part {name}: boundary of a structured Gmsh hex mesh ({hexes} hexes, size {size}),"
                f" tools/gmsh_hex_parts.py\n")
        for p in points:
            f.write("v %.9g %.9g %.9g\n" % p)
        for q in quads:
            f.write("f %d %d %d %d\n" % tuple(v + 1 for v in q))
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir", nargs="?", default=os.path.join(os.path.dirname(__file__), "..", "tests", "data", "hex"))
    ap.add_argument("--part", action="append", choices=PARTS, help="part to write (default: all)")
    ap.add_argument("--size", type=float, default=0.125, help="target edge length")
    args = ap.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", int(os.environ.get("GMSH_VERBOSE", "0")))
        for name in args.part or PARTS:
            gmsh.model.add(name)
            build(name, args.size)
            gmsh.option.setNumber("Mesh.RecombineAll", 1)
            gmsh.model.mesh.generate(3)
            points, quads, hexes = boundary_quads()
            path = os.path.join(args.out_dir, name + ".obj")
            write_obj(path, name, args.size, points, quads, hexes)
            print(f"{path}: {len(quads)} quads, {len(points)} vertices (from {hexes} Gmsh hexes)", file=sys.stderr)
            gmsh.model.remove()
    finally:
        gmsh.finalize()


if __name__ == "__main__":
    main()
