#!/usr/bin/python3
"""Writes one small quad surface (models/block.obj) and its triangulation as meshio and Gmsh
write them in each format (ASCII and binary twins), plus a big-endian PLY and a VTU with raw
appended data that neither writes. tests/external_tools_test.py makes them all and checks that
every twin meshes like its ASCII one; tests/data/io/interop/ keeps the binary ones (and an ASCII
STL) for the default suite (tests/io_test.cpp).

    /usr/bin/python3 tools/make_interop_samples.py OUT_DIR
"""
import os
import struct
import sys

import meshio
import numpy as np


def read_obj(path):
    pts, quads = [], []
    for line in open(path):
        w = line.split()
        if not w:
            continue
        if w[0] == "v":
            pts.append([float(x) for x in w[1:4]])
        elif w[0] == "f":
            quads.append([int(x.split("/")[0]) - 1 for x in w[1:]])
    return np.array(pts), np.array(quads)


def appended_raw_vtu(path, pts, cells, cell_type):
    """A VTU with raw appended arrays, UInt64 headers, big-endian (VTK can write this)."""
    arrays = [("Points", "Float64", 3, pts.astype(">f8").tobytes()),
              ("connectivity", "Int32", 1, cells.astype(">i4").tobytes()),
              ("offsets", "Int64", 1, (np.arange(1, len(cells) + 1) * cells.shape[1]).astype(">i8").tobytes()),
              ("types", "UInt8", 1, np.full(len(cells), cell_type, dtype="u1").tobytes())]
    blob, offsets = b"", []
    for _, _, _, data in arrays:
        offsets.append(len(blob))
        blob += struct.pack(">Q", len(data)) + data
    def da(i, parent_attr=""):
        name, typ, comps, _ = arrays[i]
        return (f'<DataArray type="{typ}" Name="{name}" NumberOfComponents="{comps}" '
                f'format="appended" offset="{offsets[i]}"/>\n')
    head = ('<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" byte_order="BigEndian" '
            'header_type="UInt64">\n<UnstructuredGrid>\n'
            f'<Piece NumberOfPoints="{len(pts)}" NumberOfCells="{len(cells)}">\n'
            f'<Points>\n{da(0)}</Points>\n<Cells>\n{da(1)}{da(2)}{da(3)}</Cells>\n</Piece>\n</UnstructuredGrid>\n'
            '<AppendedData encoding="raw">\n_')
    with open(path, "wb") as f:
        f.write(head.encode() + blob + b"\n</AppendedData>\n</VTKFile>\n")


def big_endian_ply(path, pts, quads):
    """A binary big-endian PLY (meshio writes only little endian), with a skipped property."""
    head = ("ply\nformat binary_big_endian 1.0\ncomment hexcycle test\n"
            f"element vertex {len(pts)}\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\n"
            f"element face {len(quads)}\nproperty list uchar int vertex_indices\nend_header\n")
    body = b"".join(struct.pack(">dddB", *p, 7) for p in pts)
    body += b"".join(struct.pack(">B4i", 4, *q) for q in quads)
    with open(path, "wb") as f:
        f.write(head.encode() + body)


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    pts, quads = read_obj(os.path.join(root, "models", "block.obj"))
    tris = np.array([t for q in quads for t in ([q[0], q[1], q[2]], [q[0], q[2], q[3]])])
    quad_mesh = meshio.Mesh(pts, [("quad", quads)])
    tri_mesh = meshio.Mesh(pts, [("triangle", tris)])
    w = lambda name, mesh, **kw: meshio.write(os.path.join(out, name), mesh, **kw)
    # meshio: the ASCII twin and each binary layout.
    w("meshio_ascii.vtu", quad_mesh, binary=False)
    w("meshio_base64.vtu", quad_mesh, binary=True, compression=None)
    w("meshio_zlib.vtu", quad_mesh)  # meshio's default: base64, zlib
    w("meshio_ascii.vtk", quad_mesh, binary=False)
    w("meshio_binary.vtk", quad_mesh, binary=True)
    w("meshio_ascii.ply", quad_mesh, binary=False)
    w("meshio_binary.ply", quad_mesh, binary=True)
    w("meshio_ascii.stl", tri_mesh, binary=False)
    w("meshio_binary.stl", tri_mesh, binary=True)
    w("meshio_ascii22.msh", quad_mesh, file_format="gmsh22", binary=False)
    w("meshio_binary22.msh", quad_mesh, file_format="gmsh22", binary=True)
    w("meshio_ascii41.msh", quad_mesh, file_format="gmsh", binary=False)
    w("meshio_binary41.msh", quad_mesh, file_format="gmsh", binary=True)
    appended_raw_vtu(os.path.join(out, "raw_appended.vtu"), pts, quads, 9)
    big_endian_ply(os.path.join(out, "big_endian.ply"), pts, quads)
    # Gmsh: the quad surface from its own MSH, saved in each of its formats.
    import gmsh
    gmsh.initialize(["-noenv"])
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.open(os.path.join(out, "meshio_ascii41.msh"))
    for name, binary, version in [("gmsh_ascii41.msh", 0, 4.1), ("gmsh_binary41.msh", 1, 4.1),
                                  ("gmsh_ascii22.msh", 0, 2.2), ("gmsh_binary22.msh", 1, 2.2),
                                  ("gmsh_ascii.vtk", 0, 4.1), ("gmsh_binary.vtk", 1, 4.1)]:
        gmsh.option.setNumber("Mesh.Binary", binary)
        gmsh.option.setNumber("Mesh.MshFileVersion", version)
        gmsh.write(os.path.join(out, name))
    gmsh.clear()
    gmsh.open(os.path.join(out, "meshio_ascii.stl"))
    for name, binary in [("gmsh_ascii.stl", 0), ("gmsh_binary.stl", 1)]:
        gmsh.option.setNumber("Mesh.Binary", binary)
        gmsh.write(os.path.join(out, name))
    gmsh.finalize()


if __name__ == "__main__":
    main()
