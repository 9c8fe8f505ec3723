#!/usr/bin/python3
"""Triangle and quad surfaces of CAD-like parts with holes (genus > 0), made by Gmsh's OpenCASCADE
kernel, for hexcycle's tests and benchmarks of solids with handles.

Usage:
  /usr/bin/python3 tools/gmsh_holed_parts.py [OUT_DIR] [--part NAME ...] [--size H] [--quads]

Writes OUT_DIR/NAME_tri.obj (Gmsh's triangles) and, with --quads, OUT_DIR/NAME_quad.obj (Gmsh's
recombined quads, whose chords cross themselves). Default OUT_DIR tests/data/handles.

Parts (model units):
  torus      solid torus, radii 1 and 0.4                                       genus 1
  washer     disk of radius 1, height 0.3, with a centre hole of radius 0.4          genus 1
  flange     disk of radius 1.2, height 0.3, centre hole 0.35, four bolt holes 0.12   genus 5
  bracket    2 x 1 x 0.3 plate with a 1 x 0.25 slot and an upright 1 x 0.3 x 0.8 tab  genus 1
  plate3     3 x 1 x 0.25 plate with three round holes of radius 0.2                  genus 3
"""

import argparse
import math
import os
import sys

import gmsh

PARTS = ("torus", "washer", "flange", "bracket", "plate3")


def build(name):
    occ = gmsh.model.occ
    if name == "torus":
        occ.addTorus(0, 0, 0, 1, 0.4)
    elif name == "washer":
        a = occ.addCylinder(0, 0, 0, 0, 0, 0.3, 1)
        b = occ.addCylinder(0, 0, -0.1, 0, 0, 0.5, 0.4)
        occ.cut([(3, a)], [(3, b)])
    elif name == "flange":
        a = occ.addCylinder(0, 0, 0, 0, 0, 0.3, 1.2)
        tools = [(3, occ.addCylinder(0, 0, -0.1, 0, 0, 0.5, 0.35))]
        for k in range(4):
            t = 2 * math.pi * k / 4
            tools.append((3, occ.addCylinder(0.8 * math.cos(t), 0.8 * math.sin(t), -0.1, 0, 0, 0.5, 0.12)))
        occ.cut([(3, a)], tools)
    elif name == "bracket":
        base = occ.addBox(0, 0, 0, 2, 1, 0.3)
        tab = occ.addBox(0, 0, 0.3, 0.3, 1, 0.8)
        fused, _ = occ.fuse([(3, base)], [(3, tab)])
        slot = occ.addBox(0.7, 0.375, -0.1, 1, 0.25, 0.5)
        occ.cut(fused, [(3, slot)])
    elif name == "plate3":
        a = occ.addBox(0, 0, 0, 3, 1, 0.25)
        tools = [(3, occ.addCylinder(0.5 + k, 0.5, -0.1, 0, 0, 0.45, 0.2)) for k in range(3)]
        occ.cut([(3, a)], tools)
    else:
        raise ValueError(name)
    occ.synchronize()


def write_obj(path, name, size, quads):
    tags, coords, _ = gmsh.model.mesh.getNodes()
    index = {int(t): i for i, t in enumerate(tags)}
    faces = []
    for etype, _, nodes in zip(*gmsh.model.mesh.getElements(2)):
        n = 3 if etype == 2 else 4 if etype == 3 else 0
        if n == 0:
            continue
        for k in range(0, len(nodes), n):
            faces.append([index[int(v)] for v in nodes[k:k + n]])
    used = sorted({v for f in faces for v in f})
    new = {v: i + 1 for i, v in enumerate(used)}
    with open(path, "w") as out:
        out.write(f"# part {name}, Gmsh OpenCASCADE, size {size}, {'quads' if quads else 'triangles'}\n")
        for v in used:
            out.write("v %.9g %.9g %.9g\n" % tuple(coords[3 * v:3 * v + 3]))
        for f in faces:
            out.write("f " + " ".join(str(new[v]) for v in f) + "\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out", nargs="?", default="tests/data/handles")
    ap.add_argument("--part", action="append", choices=PARTS)
    ap.add_argument("--size", type=float, default=0.15)
    ap.add_argument("--quads", action="store_true")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for name in args.part or PARTS:
        for quads in ([False, True] if args.quads else [False]):
            # A fresh Gmsh per surface: recombining after an earlier model crashes Gmsh 4.11.
            gmsh.initialize()
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.model.add(name)
            build(name)
            gmsh.option.setNumber("Mesh.MeshSizeMin", args.size)
            gmsh.option.setNumber("Mesh.MeshSizeMax", args.size)
            gmsh.option.setNumber("Mesh.RecombineAll", 1 if quads else 0)
            gmsh.option.setNumber("Mesh.Algorithm", 6)
            gmsh.model.mesh.generate(2)
            path = os.path.join(args.out, f"{name}_{'quad' if quads else 'tri'}.obj")
            write_obj(path, name, args.size, quads)
            print("wrote", path, file=sys.stderr)
            gmsh.finalize()


if __name__ == "__main__":
    main()
