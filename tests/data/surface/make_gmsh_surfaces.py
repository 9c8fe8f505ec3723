#!/usr/bin/python3
"""Regenerates the Gmsh surfaces used by tests/surface_test.cpp (needs python3-gmsh).

Each model is meshed as the closed boundary of an OpenCASCADE solid and written as OBJ:
  *_quad.obj  recombined quad surfaces (Mesh.RecombineAll = 1, full-quad blossom)
  *_tri.obj   triangle surfaces
Usage: /usr/bin/python3 make_gmsh_surfaces.py  (writes next to this script)
"""
import os
import gmsh

HERE = os.path.dirname(os.path.abspath(__file__))


def part(name):
    occ = gmsh.model.occ
    if name == "boss":      # a block with a cylindrical boss on top
        b = occ.addBox(0, 0, 0, 2, 1.2, 0.6)
        c = occ.addCylinder(1, 0.6, 0.6, 0, 0, 0.5, 0.35)
        occ.fuse([(3, b)], [(3, c)])
    elif name == "lblock":  # an L-shaped block
        a = occ.addBox(0, 0, 0, 2, 1, 1)
        b = occ.addBox(0, 0, 1, 1, 1, 1)
        occ.fuse([(3, a)], [(3, b)])
    elif name == "ball":
        occ.addSphere(0, 0, 0, 1)
    elif name == "chamfer":  # a block with a slanted cut through its top (faces of aspect about 3)
        a = occ.addBox(0, 0, 0, 2, 1, 0.8)
        w = occ.addWedge(1.2, -0.1, 0.3, 0.9, 1.2, 0.6)
        occ.cut([(3, a)], [(3, w)])
    elif name == "notch":   # a block with a wedge cut from one edge
        a = occ.addBox(0, 0, 0, 2, 1, 1)
        w = occ.addWedge(0.6, -0.1, 0.5, 0.8, 1.2, 0.6)
        occ.cut([(3, a)], [(3, w)])
    occ.synchronize()


def write_obj(path):
    tags, coords, _ = gmsh.model.mesh.getNodes()
    index = {int(t): i for i, t in enumerate(tags)}
    faces = []
    for dim, tag in gmsh.model.getEntities(2):
        types, _, nodes = gmsh.model.mesh.getElements(dim, tag)
        for t, n in zip(types, nodes):
            k = {2: 3, 3: 4}[int(t)]
            for i in range(0, len(n), k):
                faces.append([index[int(v)] for v in n[i:i + k]])
    used = sorted({v for f in faces for v in f})
    remap = {v: i for i, v in enumerate(used)}
    with open(path, "w") as out:
        out.write("# gmsh %s, %d faces\n" % (gmsh.__version__, len(faces)))
        for v in used:
            out.write("v %.9g %.9g %.9g\n" % tuple(coords[3 * v:3 * v + 3]))
        for f in faces:
            out.write("f " + " ".join(str(remap[v] + 1) for v in f) + "\n")


def main():
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    for name, size in [("boss", 0.35), ("lblock", 0.5), ("ball", 0.6), ("notch", 0.4), ("chamfer", 0.3)]:
        for kind in ["quad", "tri"]:
            gmsh.model.add(name)
            part(name)
            gmsh.option.setNumber("Mesh.MeshSizeMin", size)
            gmsh.option.setNumber("Mesh.MeshSizeMax", size)
            gmsh.option.setNumber("Mesh.RecombineAll", 1 if kind == "quad" else 0)
            gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 1)
            gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 1 if kind == "quad" else 0)
            gmsh.model.mesh.generate(2)
            write_obj(os.path.join(HERE, "%s_%s.obj" % (name, kind)))
            gmsh.model.remove()
    gmsh.finalize()


if __name__ == "__main__":
    main()
