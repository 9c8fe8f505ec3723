#!/usr/bin/python3
"""Quad surface meshes of assemblies (several volumes sharing faces) made by Gmsh, for
hexcycle's reader tests.

Usage:
  /usr/bin/python3 tools/make_assemblies.py [OUT_DIR] [--only NAME ...] [--size H] [--mixed]

Each assembly is built with the OpenCASCADE kernel as the BooleanFragments of its solids, so
that a face two solids share is one surface entity bounding both volumes. Only the surfaces
are meshed (2D), all quads: Frontal-Delaunay triangulation (Mesh.Algorithm = 6), blossom
recombination (Mesh.RecombineAll = 1, Mesh.RecombinationAlgorithm = 1), then one uniform
split of every element into quads (Mesh.SubdivisionAlgorithm = 1), as in
tools/gmsh_quad_surface.py (whose docstring says why not Mesh.Algorithm = 8). Each volume
becomes one physical surface group holding every surface that bounds it, named after the
volume, so a shared surface is in two groups: MSH 2.2 then writes its elements once per
group, MSH 4.1 once with two physical tags on its entity. Each assembly is saved as
OUT_DIR/NAME.msh22.msh (MSH 2.2 ASCII) and OUT_DIR/NAME.msh (MSH 4.1 ASCII); default
OUT_DIR tests/data/assembly.

Assemblies (H the target edge length of the final quads, default 1, which gives 250 to 400
quads per assembly: Gmsh's coarsest meshes of these faces):
  two_boxes     box1 = [0,1]^3 and box2 = [1,2]x[0,1]x[0,1], sharing the face x = 1
  three_boxes   box1 = [0,1]^3, box2 = [1,2]x[0,1]x[0,1], box3 = [0,1]x[1,2]x[0,1]: three
                volumes meet along the edge x = y = 1 (a branching edge, in four faces)
  cylinder_box  box = [0,2]x[0,2]x[0,1] and a cylinder (radius 0.5, axis z through (1,1),
                z in [0.5,1.5]) pushed half-way into it: the cylinder's lower half is cut out
                of the box, so they share a curved face (and a disc)
  step_boxes    box1 = [0,1]^3 and box2 = [1,2]x[0,1]x[0,0.5]: box2 is lower, so it shares
                only part of box1's face x = 1
  holed_block   plate = [0,2]x[0,2]x[0,0.5] with a round through hole (radius 0.4 about
                (1.2, 1.2)) and block = [0,2]x[0,0.6]x[0.5,1] on its top beside the hole: a
                region with a handle (genus 1) sharing part of a face with a ball

Two runs may mesh cylinder_box and step_boxes differently (Gmsh 4.8 seems to order some of
its work by memory address: with address randomization off, runs of one command line agree),
so the files are not golden: the tests check their properties (every group closes, the 2.2
and 4.1 files agree, the shared faces lie where the volumes touch), not their bytes.

Needs python3-gmsh (Debian), hence /usr/bin/python3.
"""

import argparse
import os
import sys

import gmsh
from gmsh_quad_surface import mesh_quads  # the same quad options as the single parts

ASSEMBLIES = ["two_boxes", "three_boxes", "cylinder_box", "step_boxes", "holed_block"]


def build(name):
    """Adds the solids of the assembly and fragments them; returns (volume tag, name) per solid."""
    occ = gmsh.model.occ
    if name == "two_boxes":
        solids = [occ.addBox(0, 0, 0, 1, 1, 1), occ.addBox(1, 0, 0, 1, 1, 1)]
        names = ["box1", "box2"]
    elif name == "three_boxes":
        solids = [occ.addBox(0, 0, 0, 1, 1, 1), occ.addBox(1, 0, 0, 1, 1, 1), occ.addBox(0, 1, 0, 1, 1, 1)]
        names = ["box1", "box2", "box3"]
    elif name == "cylinder_box":
        box = occ.addBox(0, 0, 0, 2, 2, 1)
        cylinder = occ.addCylinder(1, 1, 0.5, 0, 0, 1, 0.5)
        # The box without the cylinder's lower half, so that the two do not overlap.
        cut, _ = occ.cut([(3, box)], [(3, cylinder)], removeTool=False)
        solids = [cut[0][1], cylinder]
        names = ["box", "cylinder"]
    elif name == "step_boxes":
        solids = [occ.addBox(0, 0, 0, 1, 1, 1), occ.addBox(1, 0, 0, 1, 1, 0.5)]
        names = ["box1", "box2"]
    elif name == "holed_block":
        plate = occ.addBox(0, 0, 0, 2, 2, 0.5)
        hole = occ.addCylinder(1.2, 1.2, -0.1, 0, 0, 0.7, 0.4)
        cut, _ = occ.cut([(3, plate)], [(3, hole)])
        solids = [cut[0][1], occ.addBox(0, 0, 0.5, 2, 0.6, 0.5)]
        names = ["plate", "block"]
    else:
        raise SystemExit(f"unknown assembly '{name}' ({', '.join(ASSEMBLIES)})")
    # The solids do not overlap; their fragments share the faces where they touch.
    _, mapping = occ.fragment([(3, solids[0])], [(3, s) for s in solids[1:]])
    occ.synchronize()
    volumes = []
    for frags, volume_name in zip(mapping, names):
        tags = [t for d, t in frags if d == 3]
        if len(tags) != 1:
            raise SystemExit(f"{name}: {volume_name} is {len(tags)} volumes after the fragments, expected 1")
        volumes.append((tags[0], volume_name))
    return volumes


def mesh(volumes, size, mixed):
    for group, (volume, volume_name) in enumerate(volumes, start=1):
        surfaces = [t for d, t in gmsh.model.getBoundary([(3, volume)], oriented=False) if d == 2]
        gmsh.model.addPhysicalGroup(2, sorted(surfaces), group)
        gmsh.model.setPhysicalName(2, group, volume_name)
    if not mixed:
        mesh_quads(size)
        return
    # Quads and the triangles the simple recombination leaves (no subdivision).
    gmsh.option.setNumber("Mesh.Algorithm", 6)
    gmsh.option.setNumber("Mesh.RecombineAll", 1)
    gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 0)
    gmsh.option.setNumber("Mesh.MeshSizeMax", size)
    gmsh.option.setNumber("Mesh.MeshSizeMin", size)
    gmsh.model.mesh.generate(2)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir", nargs="?", default=os.path.normpath(os.path.join(here, "..", "tests", "data", "assembly")))
    ap.add_argument("--only", nargs="+", choices=ASSEMBLIES, default=ASSEMBLIES)
    ap.add_argument("--size", type=float, default=1.0, help="target edge length of the final quads")
    ap.add_argument("--mixed", action="store_true",
                    help="quads and triangles (simple recombination, no subdivision), saved as NAME_mixed.msh (MSH 4.1) only")
    args = ap.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        for name in args.only:
            gmsh.clear()
            gmsh.model.add(name)
            volumes = build(name)
            mesh(volumes, args.size, args.mixed)
            types, tags, _ = gmsh.model.mesh.getElements(2)
            counts = {gmsh.model.mesh.getElementProperties(t)[0]: len(x) for t, x in zip(types, tags)}
            if not args.mixed and set(counts) != {"Quadrilateral 4"}:
                raise SystemExit(f"{name}: not all quads: {counts}")
            gmsh.option.setNumber("Mesh.Binary", 0)
            for version, suffix in [(4.1, "_mixed.msh")] if args.mixed else [(2.2, ".msh22.msh"), (4.1, ".msh")]:
                out = os.path.join(args.out_dir, name + suffix)
                gmsh.option.setNumber("Mesh.MshFileVersion", version)
                gmsh.write(out)
                print(f"{out}: {counts}, {os.path.getsize(out)} bytes", file=sys.stderr)
    finally:
        gmsh.finalize()


if __name__ == "__main__":
    main()
