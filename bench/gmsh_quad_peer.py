#!/usr/bin/python3
"""Gmsh as the peer for the surface stage's fit: all-quad surfaces of the bundled parts.

Meshes the OpenCASCADE part of tests/data/surface/make_gmsh_surfaces.py (boss, notch, chamfer,
lblock, ball) as an all-quad surface in Gmsh's three ways (Mesh.RecombineAll = 1 and
Mesh.RecombinationAlgorithm 2 "simple full-quad", 3 "blossom full-quad", or 1 "blossom" with
Mesh.SubdivisionAlgorithm 1, written "1+sub": every element split into quads, as the bundled
*_quad.obj were made) at Gmsh sizes factor x SIZE for each factor given. Each mesh is measured
as hexcycle's report does: the length of every edge over SIZE (median = the element at
floor((n - 1) / 2) of the sorted ratios, in-band = fraction within 0.8-1.25, mean |log|).
Full-quad meshing and the subdivision split a recombined mesh, so edges come out at about half
of Gmsh's size: the factors let Gmsh try larger sizes.

Prints one JSON object per setting on a line, and last {"best": ...}: the all-quad setting with
the smallest mean |log| (the peer at its best for this size; null, and exit status 1, when no
setting gave one). Each setting runs in its own process: Gmsh aborts on some (Gmsh 4.8's
full-quad recombinations stop on the periodic surfaces of the boss and the ball, "not ready yet
for periodic surfaces", with an uncaught C++ exception); such a setting prints {"failed": ...}.

  /usr/bin/python3 bench/gmsh_quad_peer.py PART SIZE [--factors 1,1.5,2,3] [--algs 2,3,1+sub]
      [--hex [--hex-factor 2] [--bin build/hexcycle]]

With --hex it also meshes the solid: tetrahedra at hex-factor x SIZE split into four hexahedra
each (Mesh.SubdivisionAlgorithm 2, Gmsh's way to an all-hex mesh of any solid; the split halves
the edges, hence the factor 2), measured by `hexcycle quality` (hexes, smallest and mean scaled
Jacobian) and by the fit of its boundary quads as above, printed as {"hex": ...} before the
last line.

Needs python3-gmsh (Debian's gmsh module is for /usr/bin/python3). Used by
bench/gmsh_parts_sweep.py --peer.
"""
import argparse
import importlib.util
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import gmsh

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def failure(p):
    """Why a finished subprocess failed: the last line of its stderr, else its exit status."""
    return (p.stderr.strip().splitlines() or ["exit %d" % p.returncode])[-1]


def load_parts():
    path = os.path.join(ROOT, "tests", "data", "surface", "make_gmsh_surfaces.py")
    spec = importlib.util.spec_from_file_location("make_gmsh_surfaces", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.part


def measure(size):
    """Quads, triangles and the edge length / size figures of the current 2D mesh."""
    tags, xyz, _ = gmsh.model.mesh.getNodes()
    point = {int(t): xyz[3 * i:3 * i + 3] for i, t in enumerate(tags)}
    edges, quads, triangles = set(), 0, 0
    for dim, tag in gmsh.model.getEntities(2):
        types, _, nodes = gmsh.model.mesh.getElements(dim, tag)
        for t, n in zip(types, nodes):
            k = {2: 3, 3: 4}.get(int(t))
            if k is None:
                continue
            if k == 3:
                triangles += len(n) // 3
            else:
                quads += len(n) // 4
            for i in range(0, len(n), k):
                f = [int(v) for v in n[i:i + k]]
                for j in range(k):
                    a, b = f[j], f[(j + 1) % k]
                    edges.add((min(a, b), max(a, b)))
    r = sorted(math.dist(point[a], point[b]) / size for a, b in edges)
    return {
        "quads": quads,
        "triangles": triangles,
        "median": r[(len(r) - 1) // 2],
        "in_band": sum(1 for x in r if 0.8 <= x <= 1.25) / len(r),
        "mean_abs_log": sum(abs(math.log(x)) for x in r) / len(r),
    }


def generate(part_name, gmsh_size, dim, options):
    """Meshes the part in dimension dim at Gmsh size gmsh_size with the given Gmsh options;
    returns the seconds taken (Gmsh stays initialised: the caller measures and finalises)."""
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.add(part_name)
    load_parts()(part_name)
    if not gmsh.model.getEntities(3):
        sys.exit(f"gmsh_quad_peer.py: no part named {part_name!r} in make_gmsh_surfaces.py")
    gmsh.option.setNumber("Mesh.MeshSizeMin", gmsh_size)
    gmsh.option.setNumber("Mesh.MeshSizeMax", gmsh_size)
    for name, value in options.items():
        gmsh.option.setNumber(name, value)
    start = time.perf_counter()
    gmsh.model.mesh.generate(dim)
    return time.perf_counter() - start


def mesh_one(part_name, size, alg, factor):
    """Meshes one setting and prints its row (run in a child process)."""
    seconds = generate(part_name, factor * size, 2, {
        "Mesh.RecombineAll": 1,
        "Mesh.RecombinationAlgorithm": int(alg.split("+")[0]),
        "Mesh.SubdivisionAlgorithm": 1 if alg.endswith("+sub") else 0,
    })
    print(json.dumps({"alg": alg, "factor": factor, "seconds": seconds, **measure(size)}))
    gmsh.finalize()


def mesh_hex(part_name, size, factor, path):
    """Meshes the solid as hexahedra split from tetrahedra, writes it to path, prints its fit."""
    seconds = generate(part_name, factor * size, 3, {"Mesh.SubdivisionAlgorithm": 2})
    gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
    gmsh.write(path)
    print(json.dumps({"factor": factor, "seconds": seconds, "boundary": measure(size)}))
    gmsh.finalize()


def run_hex(args):
    """The --hex row: Gmsh's hexes of the solid and their quality by hexcycle."""
    if not os.access(args.bin, os.X_OK):
        return {"failed": f"no hexcycle binary at {args.bin} (--bin)"}
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "peer.msh")
        p = subprocess.run([sys.executable, os.path.abspath(__file__), args.part, str(args.size), "--one-hex",
                            str(args.hex_factor), path], capture_output=True, text=True)
        if p.returncode != 0:
            return {"failed": failure(p)}
        row = json.loads(p.stdout.strip().splitlines()[-1])
        q = subprocess.run([args.bin, "quality", path, "--worst", "0"], capture_output=True, text=True)
        if q.returncode != 0:
            return {"failed": "hexcycle quality: " + failure(q)}
        quality = json.loads(q.stdout)
        row.update({"hexes": quality["hexes"], "min_sj": quality["min_scaled_jacobian"],
                    "mean_sj": quality["avg_scaled_jacobian"], "inverted": quality["inverted"]})
        return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("part", help="boss, notch, chamfer, lblock or ball")
    ap.add_argument("size", type=float, help="the target edge length")
    ap.add_argument("--factors", default="1,1.5,2,3", help="Gmsh sizes tried, as multiples of SIZE")
    ap.add_argument("--algs", default="2,3,1+sub", help="Mesh.RecombinationAlgorithm values tried (+sub: subdivided)")
    ap.add_argument("--hex", action="store_true", help="also mesh the solid as hexahedra split from tetrahedra")
    ap.add_argument("--hex-factor", type=float, default=2, help="the tetrahedra's size, as a multiple of SIZE")
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "hexcycle"), help="hexcycle, for the hexes' quality")
    ap.add_argument("--one", nargs=2, metavar=("ALG", "FACTOR"), help=argparse.SUPPRESS)
    ap.add_argument("--one-hex", nargs=2, metavar=("FACTOR", "PATH"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if not args.size > 0:
        ap.error(f"SIZE must be positive, not {args.size}")
    if args.one:
        mesh_one(args.part, args.size, args.one[0], float(args.one[1]))
        return
    if args.one_hex:
        mesh_hex(args.part, args.size, float(args.one_hex[0]), args.one_hex[1])
        return
    best = None
    for alg in args.algs.split(","):
        for factor in (float(f) for f in args.factors.split(",")):
            p = subprocess.run([sys.executable, os.path.abspath(__file__), args.part, str(args.size), "--one", str(alg),
                                str(factor)], capture_output=True, text=True)
            if p.returncode != 0:
                reason = failure(p)
                print(json.dumps({"alg": alg, "factor": factor, "failed": reason}), flush=True)
                continue
            row = json.loads(p.stdout.strip().splitlines()[-1])
            print(json.dumps(row), flush=True)
            if row["triangles"] == 0 and (best is None or row["mean_abs_log"] < best["mean_abs_log"]):
                best = row
    if args.hex:
        print(json.dumps({"hex": run_hex(args)}), flush=True)
    print(json.dumps({"best": best}))
    if best is None:
        sys.exit(f"gmsh_quad_peer.py: no all-quad mesh of {args.part} at {args.size}")


if __name__ == "__main__":
    main()
