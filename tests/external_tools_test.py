#!/usr/bin/python3
"""Checks that the files hexcycle writes load in the tools people use: meshio and Gmsh (and
VTK's own readers when the vtk Python module is there), counting cells of each kind.

Usage: external_tools_test.py HEXCYCLE_BINARY SOURCE_DIR WORK_DIR

Surfaces are written fresh by `hexcycle shape`; hex meshes are the golden files of
tests/data/io (io_test checks that our writers reproduce them byte for byte). hex_regions.* has
two named regions ("lower", "upper", two hexahedra each) and named boundary quads ("bottom");
each tool must also see its regions: Gmsh one named physical volume per region, meshio the
VTK/VTU cell data `region` and the MEDIT references. A tool that is not installed is skipped
with a message; exit code 77 (ctest SKIP_RETURN_CODE) when none is. An assembly
(tests/data/assembly/three_boxes.msh, three Gmsh boxes along a branching edge) is meshed by
`hexcycle mesh` into .msh, .vtu and .mesh: Gmsh must see one named physical volume per region
(box1, box2, box3) and positive Jacobians, meshio three region values in each file.
The per-hex cell arrays scaled_jacobian and condition of our VTK/VTU hex meshes must read in
meshio (and VTK) with the figures `hexcycle quality` prints. Readers: models/block.obj as
meshio and Gmsh write it in each format, ASCII and binary (tools/make_interop_samples.py: STL,
PLY, VTU ASCII/base64/zlib/appended raw, legacy VTK, MSH 2.2 and 4.1), must each mesh
(`hexcycle mesh --size 0.7`) to the same bytes as its ASCII twin.
Run with /usr/bin/python3: Debian's python3-gmsh and python3-meshio live there.
"""

import json

import os
import subprocess
import sys


def main():
    if len(sys.argv) != 4:
        print(__doc__)
        return 2
    binary, source, work = sys.argv[1:]
    os.makedirs(work, exist_ok=True)
    data = os.path.join(source, "tests", "data", "io")

    # (file, {cell kind: count}); kinds as meshio names them.
    surfaces = []
    box_quads = 2 * (2 * 3 + 3 * 1 + 1 * 2)
    for ext in ["obj", "vtk", "off", "msh"]:
        out = os.path.join(work, f"box.{ext}")
        subprocess.run([binary, "-q", "shape", "box", "-n", "2", "3", "1", "-o", out], check=True)
        surfaces.append((out, {"quad": box_quads}))
    sphere = os.path.join(work, "sphere.vtk")
    subprocess.run([binary, "-q", "shape", "sphere", "-n", "3", "-o", sphere], check=True)
    surfaces.append((sphere, {"quad": 6 * 9}))
    hexes = [(os.path.join(data, f"hex_2x1x1.{ext}"), {"hexahedron": 2}) for ext in ["vtk", "vtu", "msh", "mesh"]]
    # The .msh and .mesh hex files also hold the 10 boundary quads.
    hexes = [(f, dict(c, quad=10) if f.endswith((".msh", ".mesh")) else c) for f, c in hexes]
    regions = {ext: os.path.join(data, f"hex_regions.{ext}") for ext in ["vtk", "vtu", "msh", "mesh"]}
    # Its 16 boundary quads: 2 at the bottom (group 1, "bottom"), 14 elsewhere (group 2, no name).
    hexes += [(f, dict({"hexahedron": 4}, **({"quad": 16} if f.endswith((".msh", ".mesh")) else {}))) for f in regions.values()]
    region_of_hex = [1, 1, 2, 2]
    files = surfaces + hexes
    # An assembly: one glued mesh with a region per Gmsh volume.
    assembly = {}
    for ext in ["msh", "vtu", "mesh"]:
        assembly[ext] = os.path.join(work, f"three_boxes.hex.{ext}")
        subprocess.run([binary, "-q", "mesh", os.path.join(source, "tests", "data", "assembly", "three_boxes.msh"), "-o",
                        assembly[ext]], check=True)

    failures = []
    ran = 0

    def check(tool, path, got, want):
        if got != want:
            failures.append(f"{tool}: {os.path.basename(path)}: cells {got}, expected {want}")
        else:
            print(f"ok   {tool:7s} {os.path.basename(path)}: {got}")

    try:
        import meshio
    except ImportError:
        meshio = None
        print("SKIP meshio: the meshio module is not installed (Debian package python3-meshio)")
    if meshio:
        ran += 1
        # Every hex format of one mesh must give meshio the same connectivity: meshio converts each to VTK order.
        hex_conn = {}
        for path, want in files:
            if path.endswith(".off"):
                # meshio 5's OFF reader accepts triangles only ("Can only read triangular faces").
                print(f"skip meshio  {os.path.basename(path)}: meshio reads only triangular OFF")
                continue
            try:
                m = meshio.read(path)
            except BaseException as e:  # meshio exits on some errors
                failures.append(f"meshio: {os.path.basename(path)}: {type(e).__name__}: {e}")
                continue
            got = {}
            for block in m.cells:
                got[block.type] = got.get(block.type, 0) + len(block.data)
            check("meshio", path, got, want)
            if "hexahedron" in got:
                conn = [list(map(int, h)) for b in m.cells if b.type == "hexahedron" for h in b.data]
                stem = os.path.splitext(os.path.basename(path))[0]
                first = hex_conn.setdefault(stem, (path, conn))
                if conn != first[1]:
                    failures.append(f"meshio: {os.path.basename(path)}: hexahedra {conn} differ from "
                                    f"{os.path.basename(first[0])}: {first[1]} (node order)")
        # The regions: VTK/VTU cell data "region", MEDIT references ("medit:ref"), MSH physical tags.
        for ext, key in [("vtk", "region"), ("vtu", "region"), ("mesh", "medit:ref"), ("msh", "gmsh:physical")]:
            path = regions[ext]
            try:
                m = meshio.read(path)
                data_of = m.cell_data.get(key)
                got = None
                if data_of is not None:
                    got = [int(v) for b, d in zip(m.cells, data_of) if b.type == "hexahedron" for v in d]
            except BaseException as e:  # meshio exits on some errors
                failures.append(f"meshio: {os.path.basename(path)}: {type(e).__name__}: {e}")
                continue
            if got != region_of_hex:
                failures.append(f"meshio: {os.path.basename(path)}: cell data {key!r} of the hexahedra is {got}, "
                                f"expected {region_of_hex} (cell data: {sorted(m.cell_data)})")
            else:
                print(f"ok   meshio  {os.path.basename(path)}: {key} {got}")
            if ext == "msh":
                # meshio gives $PhysicalNames as field data: name -> [tag, dim].
                names = {k: [int(x) for x in v] for k, v in m.field_data.items()}
                want = {"bottom": [1, 2], "lower": [1, 3], "upper": [2, 3]}
                if names != want:
                    failures.append(f"meshio: {os.path.basename(path)}: physical names {names}, expected {want}")
                else:
                    print(f"ok   meshio  {os.path.basename(path)}: physical names {names}")

        # Per-hex quality arrays: as `hexcycle quality` computes them (min/avg scaled Jacobian, max condition).
        block_hex = {}
        for ext in ["vtk", "vtu"]:
            block_hex[ext] = os.path.join(work, f"ball.hex.{ext}")
            subprocess.run([binary, "-q", "mesh", os.path.join(source, "models", "ball.obj"), "-o", block_hex[ext]], check=True)
        for path in list(block_hex.values()) + [regions["vtk"], regions["vtu"]]:
            q = json.loads(subprocess.run([binary, "-q", "quality", path], check=True, capture_output=True, text=True).stdout)
            try:
                m = meshio.read(path)
                sj = [float(v) for b, d in zip(m.cells, m.cell_data["scaled_jacobian"]) if b.type == "hexahedron" for v in d]
                cond = [float(v) for b, d in zip(m.cells, m.cell_data["condition"]) if b.type == "hexahedron" for v in d]
            except BaseException as e:  # meshio exits on some errors
                failures.append(f"meshio: {os.path.basename(path)}: {type(e).__name__}: {e}")
                continue
            ok = (len(sj) == q["hexes"] and len(cond) == q["hexes"] and abs(min(sj) - q["min_scaled_jacobian"]) < 1e-12
                  and abs(sum(sj) / len(sj) - q["avg_scaled_jacobian"]) < 1e-9 and abs(max(cond) - q["max_condition"]) < 1e-9)
            if not ok:
                failures.append(f"meshio: {os.path.basename(path)}: scaled_jacobian/condition arrays ({len(sj)} values, "
                                f"min {min(sj, default=None)}, max condition {max(cond, default=None)}) disagree with "
                                f"hexcycle quality {q['hexes']} hexes, min {q['min_scaled_jacobian']}, max {q['max_condition']}")
            else:
                print(f"ok   meshio  {os.path.basename(path)}: scaled_jacobian (min {min(sj):.4f}) and condition "
                      f"(max {max(cond):.4f}) per hex, as hexcycle quality")

        for ext, key in [("vtu", "region"), ("mesh", "medit:ref"), ("msh", "gmsh:physical")]:
            path = assembly[ext]
            try:
                m = meshio.read(path)
                data_of = m.cell_data.get(key)
                got = sorted({int(v) for b, d in zip(m.cells, data_of or []) if b.type == "hexahedron" for v in d})
            except BaseException as e:  # meshio exits on some errors
                failures.append(f"meshio: {os.path.basename(path)}: {type(e).__name__}: {e}")
                continue
            if got != [1, 2, 3]:
                failures.append(f"meshio: {os.path.basename(path)}: the hexahedra's {key!r} values are {got}, expected [1, 2, 3]")
            else:
                print(f"ok   meshio  {os.path.basename(path)}: {key} values {got}")

    try:
        import gmsh
    except ImportError:
        gmsh = None
        print("SKIP gmsh: the gmsh module is not installed (Debian package python3-gmsh)")
    if gmsh:
        ran += 1
        gmsh.initialize()
        gmsh.option.setNumber("General.Terminal", 0)
        names = {"Quadrilateral 4": "quad", "Hexahedron 8": "hexahedron", "Triangle 3": "triangle"}
        try:
            for path, want in files:
                # Gmsh reads MSH, legacy VTK and MEDIT; it has no OBJ, OFF or VTU reader.
                if not path.endswith((".msh", ".vtk", ".mesh")):
                    print(f"skip gmsh    {os.path.basename(path)}: Gmsh has no reader for this format")
                    continue
                try:
                    gmsh.open(path)
                    types, tags, _ = gmsh.model.mesh.getElements()
                except Exception as e:
                    failures.append(f"gmsh: {os.path.basename(path)}: {e}")
                    continue
                got = {}
                for t, x in zip(types, tags):
                    kind = names.get(gmsh.model.mesh.getElementProperties(t)[0], str(t))
                    got[kind] = got.get(kind, 0) + len(x)
                check("gmsh", path, got, want)
                if "hexahedron" in got:
                    # Gmsh's own Jacobian at the hexahedra's centres: positive iff our node order is Gmsh's.
                    _, dets, _ = gmsh.model.mesh.getJacobians(5, [0.0, 0.0, 0.0])
                    if len(dets) == 0 or min(dets) <= 0:
                        failures.append(f"gmsh: {os.path.basename(path)}: hexahedra with Jacobian {min(dets, default=0)} <= 0")
                    else:
                        print(f"ok   gmsh    {os.path.basename(path)}: all hexahedra positively oriented")
            # One physical volume per region, with its name and its hexahedra; the named boundary group.
            path = regions["msh"]
            gmsh.open(path)
            got = {}
            for dim, tag in gmsh.model.getPhysicalGroups():
                count = 0
                for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
                    _, tags, _ = gmsh.model.mesh.getElements(dim, entity)
                    count += sum(len(t) for t in tags)
                got[(dim, tag)] = (gmsh.model.getPhysicalName(dim, tag), count)
            want = {(3, 1): ("lower", 2), (3, 2): ("upper", 2), (2, 1): ("bottom", 2), (2, 2): ("", 14)}
            if got != want:
                failures.append(f"gmsh: {os.path.basename(path)}: physical groups (dim, tag): (name, elements) {got}, "
                                f"expected {want}")
            else:
                print(f"ok   gmsh    {os.path.basename(path)}: physical groups {got}")
            # The assembly: a named physical volume per region, all hexahedra in one of them, positive Jacobians.
            path = assembly["msh"]
            gmsh.open(path)
            volumes = {}
            for dim, tag in gmsh.model.getPhysicalGroups(3):
                count = 0
                for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
                    _, tags, _ = gmsh.model.mesh.getElements(dim, entity)
                    count += sum(len(t) for t in tags)
                volumes[gmsh.model.getPhysicalName(dim, tag)] = count
            _, hex_tags, _ = gmsh.model.mesh.getElements(3)
            total = sum(len(t) for t in hex_tags)
            _, dets, _ = gmsh.model.mesh.getJacobians(5, [0.0, 0.0, 0.0])
            if sorted(volumes) != ["box1", "box2", "box3"] or sum(volumes.values()) != total or min(dets, default=0) <= 0:
                failures.append(f"gmsh: {os.path.basename(path)}: physical volumes {volumes} ({total} hexahedra), "
                                f"smallest Jacobian {min(dets, default=0)}; expected box1, box2, box3 holding every hexahedron, "
                                f"all positive")
            else:
                print(f"ok   gmsh    {os.path.basename(path)}: physical volumes {volumes}, all hexahedra positively oriented")
        finally:
            gmsh.finalize()

    try:
        import vtk
    except ImportError:
        vtk = None
        print("SKIP vtk: the vtk module is not installed (Debian package python3-vtk9); ParaView uses the same readers")
    if vtk:
        ran += 1
        kinds = {vtk.VTK_QUAD: "quad", vtk.VTK_HEXAHEDRON: "hexahedron", vtk.VTK_TRIANGLE: "triangle"}
        for path, want in files:
            if path.endswith(".vtk"):
                reader = vtk.vtkUnstructuredGridReader()
            elif path.endswith(".vtu"):
                reader = vtk.vtkXMLUnstructuredGridReader()
            elif path.endswith(".obj"):
                reader = vtk.vtkOBJReader()
            else:
                continue
            reader.SetFileName(path)
            reader.Update()
            grid = reader.GetOutput()
            got = {}
            for c in range(grid.GetNumberOfCells()):
                kind = kinds.get(grid.GetCellType(c), str(grid.GetCellType(c)))
                got[kind] = got.get(kind, 0) + 1
            check("vtk", path, got, want)
        for path in [regions["vtk"], regions["vtu"]]:
            reader = vtk.vtkUnstructuredGridReader() if path.endswith(".vtk") else vtk.vtkXMLUnstructuredGridReader()
            reader.SetFileName(path)
            reader.Update()
            cd = reader.GetOutput().GetCellData()
            if cd.GetArray("scaled_jacobian") is None or cd.GetArray("condition") is None:
                failures.append(f"vtk: {os.path.basename(path)}: no scaled_jacobian or condition cell array")
            else:
                print(f"ok   vtk     {os.path.basename(path)}: cell arrays scaled_jacobian and condition")

    # Our readers: each meshio/Gmsh twin of models/block.obj meshes to the same bytes as the ASCII one.
    if meshio and gmsh:
        samples = os.path.join(work, "interop")
        subprocess.run([sys.executable, os.path.join(source, "tools", "make_interop_samples.py"), samples], check=True,
                       capture_output=True)
        meshed = {}

        def mesh_of(name):
            if name not in meshed:
                out = os.path.join(work, "interop_" + name.replace(".", "_") + ".hex.vtk")
                r = subprocess.run([binary, "-q", "mesh", os.path.join(samples, name), "--size", "0.7", "-o", out],
                                   capture_output=True, text=True)
                meshed[name] = open(out, "rb").read() if r.returncode == 0 else "exit %d: %s" % (r.returncode, r.stderr)
            return meshed[name]

        for name in sorted(os.listdir(samples)):
            # The triangulated surface's twin is the ASCII STL; every quad surface meshes like the ASCII VTK.
            twin = "meshio_ascii.stl" if name.endswith(".stl") else "meshio_ascii.vtk"
            got, want = mesh_of(name), mesh_of(twin)
            if got != want or isinstance(got, str):
                failures.append(f"readers: {name} meshes differently from {twin}: {got if isinstance(got, str) else 'other bytes'}")
            else:
                print(f"ok   readers {name}: meshes like {twin}")

    # Face groups end to end: models/block.obj's six named sides come out as named physical surfaces
    # (Gmsh, meshio) and MEDIT references beside a volume named after the component.
    sides = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"}
    grouped = {}
    for ext in ["msh", "mesh"]:
        grouped[ext] = os.path.join(work, f"block_groups.hex.{ext}")
        subprocess.run([binary, "-q", "mesh", os.path.join(source, "models", "block.obj"), "--size", "0.5", "-o", grouped[ext]],
                       check=True)
    if gmsh:
        gmsh.initialize()
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(grouped["msh"])
        names = {(d, gmsh.model.getPhysicalName(d, t)) for d, t in gmsh.model.getPhysicalGroups()}
        empty = [(d, t) for d, t in gmsh.model.getPhysicalGroups() if len(gmsh.model.mesh.getNodesForPhysicalGroup(d, t)[0]) == 0]
        gmsh.finalize()
        want = {(2, n) for n in sides}
        if {x for x in names if x[0] == 2} != want or len([x for x in names if x[0] == 3]) != 1 or empty:
            failures.append(f"gmsh: block_groups.hex.msh: physical groups {sorted(names)}, empty {empty}")
        else:
            print(f"ok   gmsh    block_groups.hex.msh: physical surfaces {sorted(sides)} and one volume")
    if meshio:
        m = meshio.read(grouped["msh"])
        if not sides <= set(m.field_data):
            failures.append(f"meshio: block_groups.hex.msh: physical names {sorted(m.field_data)}")
        else:
            print("ok   meshio  block_groups.hex.msh: the six side names")
        m = meshio.read(grouped["mesh"])
        refs = {int(v) for b, d in zip(m.cells, m.cell_data["medit:ref"]) if b.type == "quad" for v in d}
        if len(refs) != 6:
            failures.append(f"meshio: block_groups.hex.mesh: quad references {sorted(refs)}, expected six")
        else:
            print(f"ok   meshio  block_groups.hex.mesh: quad references {sorted(refs)}")

    if failures:
        print("\n".join("FAIL " + f for f in failures))
        return 1
    if ran == 0:
        print("no external tool installed: nothing checked")
        return 77
    return 0


if __name__ == "__main__":
    sys.exit(main())
