#!/usr/bin/python3
"""Quad surface meshes of CAD-like genus-0 parts made by Gmsh, for hexcycle's tests.

Usage:
  /usr/bin/python3 tools/gmsh_quad_surface.py PART OUT.msh [--size H] [--version 4.1|2.2]

PART is one of:
  cylinder   a cylinder of radius 1, height 2
  boss       a 2x2x1 box with a cylindrical boss (radius 0.5, height 0.6) on top
  lbracket   an L-shaped bracket: two 2x0.6x1 bars fused at a right angle
  hexbox     not a surface: a 2x2x2 transfinite hexahedral mesh of the unit cube (to check
             that Gmsh's hexahedron node order reads as VTK's)

Surfaces are meshed all-quad: Frontal-Delaunay triangulation (Mesh.Algorithm = 6), blossom
recombination (Mesh.RecombineAll = 1, Mesh.RecombinationAlgorithm = 1), then one uniform
split of every element into quads (Mesh.SubdivisionAlgorithm = 1), so the final edge length
is about H. Mesh.Algorithm = 8 (Frontal-Delaunay for quads) would be the usual choice, but
it crashes in Debian 12's Gmsh 4.8.4. Every CAD face becomes a physical surface group
(tag = face tag, name "face<tag>"), so only the surface elements are saved and face groups
survive. Needs python3-gmsh (Debian), hence /usr/bin/python3.
"""

import argparse
import sys

import gmsh


def build_part(name):
    occ = gmsh.model.occ
    if name == "cylinder":
        occ.addCylinder(0, 0, 0, 0, 0, 2, 1)
    elif name == "boss":
        box = occ.addBox(-1, -1, 0, 2, 2, 1)
        boss = occ.addCylinder(0.2, 0.1, 1, 0, 0, 0.6, 0.5)
        occ.fuse([(3, box)], [(3, boss)])
    elif name == "lbracket":
        a = occ.addBox(0, 0, 0, 2, 0.6, 1)
        b = occ.addBox(0, 0, 0, 0.6, 2, 1)
        occ.fuse([(3, a)], [(3, b)])
    elif name == "hexbox":
        occ.addBox(0, 0, 0, 1, 1, 1)
    else:
        raise SystemExit(f"unknown part '{name}' (cylinder, boss, lbracket, hexbox)")
    occ.synchronize()


def mesh_quads(size):
    """Meshes the model's surfaces with all quads of about `size` (recombined, then subdivided)."""
    gmsh.option.setNumber("Mesh.Algorithm", 6)
    gmsh.option.setNumber("Mesh.RecombineAll", 1)
    gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 1)
    gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 1)
    # The subdivision halves every edge.
    gmsh.option.setNumber("Mesh.MeshSizeMax", 2 * size)
    gmsh.option.setNumber("Mesh.MeshSizeMin", size)
    gmsh.model.mesh.generate(2)


def mesh_surface(size):
    for dim, tag in gmsh.model.getEntities(2):
        p = gmsh.model.addPhysicalGroup(2, [tag], tag)
        gmsh.model.setPhysicalName(2, p, f"face{tag}")
    mesh_quads(size)


def mesh_hexbox():
    for dim, tag in gmsh.model.getEntities(1):
        gmsh.model.mesh.setTransfiniteCurve(tag, 3)
    for dim, tag in gmsh.model.getEntities(2):
        gmsh.model.mesh.setTransfiniteSurface(tag)
        gmsh.model.mesh.setRecombine(2, tag)
    for dim, tag in gmsh.model.getEntities(3):
        gmsh.model.mesh.setTransfiniteVolume(tag)
        gmsh.model.addPhysicalGroup(3, [tag], 1)
    gmsh.option.setNumber("Mesh.RecombineAll", 1)
    gmsh.option.setNumber("Mesh.Recombine3DAll", 1)
    gmsh.model.mesh.generate(3)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("part")
    ap.add_argument("out")
    ap.add_argument("--size", type=float, default=0.25, help="target edge length of the final quads")
    ap.add_argument("--version", default="4.1", choices=["4.1", "2.2"], help="MSH file version")
    args = ap.parse_args()
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add(args.part)
        build_part(args.part)
        if args.part == "hexbox":
            mesh_hexbox()
        else:
            mesh_surface(args.size)
        gmsh.option.setNumber("Mesh.MshFileVersion", float(args.version))
        gmsh.option.setNumber("Mesh.Binary", 0)
        gmsh.write(args.out)
        types, tags, _ = gmsh.model.mesh.getElements(3 if args.part == "hexbox" else 2)
        counts = {gmsh.model.mesh.getElementProperties(t)[0]: len(x) for t, x in zip(types, tags)}
        print(f"{args.out}: {counts}", file=sys.stderr)
    finally:
        gmsh.finalize()


if __name__ == "__main__":
    main()
