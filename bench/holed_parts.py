#!/usr/bin/python3
"""Solids with handles through the whole pipeline: `hexcycle shape` tori and plates with holes
at their density and refined, the pipe tee and Gmsh quad surfaces of tests/data/handles, and the
Gmsh parts of tools/gmsh_holed_parts.py, one table.

Usage: /usr/bin/python3 bench/holed_parts.py [BIN] [--timeout S] [--gmsh DIR]
BIN defaults to build/hexcycle; --gmsh DIR adds DIR/*_tri.obj at --size 0.15 (made first with
tools/gmsh_holed_parts.py DIR).
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile
import time

SHAPES = [
    ("torus 16x8", ["torus", "-n", "16", "8"]),
    ("torus 24x12", ["torus", "-n", "24", "12", "-s", "2", "0.5"]),
    ("torus 8x5 (odd meridian)", ["torus", "-n", "8", "5"]),
    ("plate, 1 hole", ["plate", "-n", "1", "2"]),
    ("plate, 3 holes", ["plate", "-n", "3", "2"]),
    ("plate, 5 holes", ["plate", "-n", "5", "2"]),
]

# Surfaces in the tree: name, path from the repository, the densities run.
FILES = [
    ("pipe tee (hollow, genus 2)", "tests/data/handles/pipe_tee.obj", [[], ["--size", "0.5"]]),
    ("Gmsh washer quads", "tests/data/handles/washer_quad.obj", [[], ["--size", "0.15"]]),
    ("Gmsh torus quads", "tests/data/handles/torus_quad.obj", [[], ["--size", "0.3"]]),
]


def run(binary, surface, extra, timeout):
    with tempfile.TemporaryDirectory() as d:
        t0 = time.time()
        try:
            p = subprocess.run([binary, "mesh", surface, "-o", os.path.join(d, "h.vtu"), "--json"] + extra,
                               capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return None, time.time() - t0
        wall = time.time() - t0
        try:
            return json.loads(p.stdout)["components"][0], wall
        except (ValueError, KeyError, IndexError):
            return {"failure": {"reason": p.stderr.strip().splitlines()[-1] if p.stderr.strip() else "?"}}, wall


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bin", nargs="?", default="build/hexcycle")
    ap.add_argument("--timeout", type=float, default=300)
    ap.add_argument("--gmsh")
    args = ap.parse_args()
    cases = []
    with tempfile.TemporaryDirectory() as d:
        for name, shape in SHAPES:
            path = os.path.join(d, name.split()[0] + "_" + "_".join(shape[2:]) + ".obj")
            subprocess.run([args.bin, "-q", "shape"] + shape + ["-o", path], check=True)
            for extra in ([], ["--size", "0.3"], ["--size", "0.2"]):
                cases.append((name, path, extra))
        here = os.path.dirname(os.path.abspath(__file__))
        for name, file, sizes in FILES:
            for extra in sizes:
                cases.append((name, os.path.join(here, "..", file), extra))
        if args.gmsh:
            for path in sorted(glob.glob(os.path.join(args.gmsh, "*_tri.obj"))):
                cases.append((os.path.basename(path), path, ["--size", "0.15"]))
        print("| instance | density | input faces | genus | quads | chords doubled | discs | hexes | SJ min | SJ avg | s |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for name, path, extra in cases:
            c, wall = run(args.bin, path, extra, args.timeout)
            density = " ".join(extra) if extra else "input"
            if c is None:
                print(f"| {name} | {density} | | | | | | timed out ({args.timeout:.0f} s) | | | {wall:.1f} |")
                continue
            h = c.get("handles", {})
            discs = ", ".join("x".join(map(str, x["disc"]["grid"])) if "grid" in x["disc"] else "alg. 1"
                              for x in h.get("cutting_cycles", []))
            hx = c.get("hex", {})
            q = hx.get("quality", {})
            if hx.get("status") == "meshed":
                res = f"{hx['hexes']} | {q['min_scaled_jacobian']:.2f} | {q['avg_scaled_jacobian']:.2f}"
            else:
                res = "failed: " + (c.get("failure") or {}).get("stage", "input") + " | | "
            inp = c.get("input", {})
            print(f"| {name} | {density} | {inp.get('faces', '')} | {inp.get('genus', '')} | {c.get('quads', '')} | "
                  f"{h.get('parity', {}).get('doubled_chords', 0)} | {discs} | {res} | {wall:.1f} |")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
