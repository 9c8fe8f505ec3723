#!/usr/bin/env python3
"""Runs hexcycle on a fixed set of cases and compares the outputs of two runs.

  same_outputs.py run --bin BIN --out DIR [--set small|full] [-j N] [--only NAME ...]
      meshes every case of the set into DIR/<case>/ (hex meshes in all four formats, surfaces,
      report.json and report.html, pictures; `mesh` cases also mesh.json, the --json summary;
      the small set writes VTK hex meshes and OBJ surfaces only)
  same_outputs.py diff A B [--tolerance T]
      compares two such trees: the same files, byte for byte, once the run times are taken out
      (report.json without "seconds" objects, mesh.json without them); with --tolerance, numbers
      in text files may differ by T relative (pictures are then not compared: a last-bit change
      moves a pixel). Exit 0 equal, 1 different (each difference listed), 2 bad usage.
  same_outputs.py record --bin BIN --golden DIR
      the small set into DIR without its pictures: the golden files of the test suite
  same_outputs.py check --bin BIN --golden DIR
      the small set into a temporary folder, then diff against DIR with tolerance 1e-9 (the test
      suite's golden-file check, ctest's `same_outputs`)

The cases are the bundled models, the configs and the tests/data surfaces, at their input density
and at uniform sizes, through `hexcycle run` jobs and `hexcycle mesh`. Use it to show that a
refactoring changes no output: `run` with the binary before and after, then `diff`.
"""
import argparse
import concurrent.futures
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def uniform(size):
    return {"type": "uniform", "size": size}


# (name, file relative to ROOT, density, stages) run as a job; density None keeps the input's.
JOB_CASES_SMALL = [
    ("block_keep", "models/block.obj", None, None),
    ("block_0.5", "models/block.obj", uniform(0.5), None),
    ("cylinder_keep", "models/cylinder.obj", None, None),
    ("box_obj_0.25", "tests/data/io/box_1x1x1.obj", uniform(0.25), None),
    ("lblock_tri_0.5", "tests/data/surface/lblock_tri.obj", uniform(0.5), None),
]
PARTS = ("ball", "boss", "chamfer", "lblock", "notch")
JOB_CASES_FULL = JOB_CASES_SMALL + [
    ("ball_keep", "models/ball.obj", None, None),
    ("ball_0.4", "models/ball.obj", uniform(0.4), None),
    ("cylinder_0.3", "models/cylinder.obj", uniform(0.3), None),
    ("block_input", "models/block.obj", {"type": "input", "scale": 0.5}, None),
    ("block_graded", "models/block.obj",
     {"type": "uniform", "size": 0.6, "groups": {"1": 0.4},
      "attractors": [{"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "size": 0.2, "growth": 1.5}]}, None),
    ("no_scheme_keep", "tests/data/scheme/no_scheme.obj", None, None),
    ("box_msh", "tests/data/io/box_1x1x1.msh", uniform(0.25), None),
    ("box_off", "tests/data/io/box_1x1x1.off", None, None),
    ("box_vtk", "tests/data/io/box_1x1x1.vtk", None, None),
    ("gmsh_boss22_input", "tests/data/io/gmsh_boss22.msh", {"type": "input"}, None),
    ("gmsh_cylinder41_input", "tests/data/io/gmsh_cylinder41.msh", {"type": "input"}, None),
    ("gmsh_lbracket41_input", "tests/data/io/gmsh_lbracket41.msh", {"type": "input"}, None),
] + [
    (f"{p}_{k}_{h}", f"tests/data/surface/{p}_{k}.obj", uniform(h), None)
    for h in (0.3, 0.2) for p in PARTS for k in ("quad", "tri")
] + [
    (f"{p}_quad_0.15", f"tests/data/surface/{p}_quad.obj", uniform(0.15), None) for p in PARTS
] + [
    (f"{p}_quad_keep", f"tests/data/surface/{p}_quad.obj", None, None) for p in ("ball", "lblock", "notch")
] + [
    (f"hex_{p}_keep", f"tests/data/hex/{p}.obj", None, None)
    for p in ("boss", "curved", "degenerate_disc", "flange", "lbracket", "stairs", "tblock", "uchannel")
] + [
    # Stage options away from their defaults, each on a part where it changes the path taken.
    ("notch_tri_0.3_pillow_always", "tests/data/surface/notch_tri.obj", uniform(0.3), {"hex": {"pillow": "always"}}),
    ("notch_tri_0.3_pillow_never", "tests/data/surface/notch_tri.obj", uniform(0.3), {"hex": {"pillow": "never"}}),
    ("lblock_quad_0.3_split_never", "tests/data/surface/lblock_quad.obj", uniform(0.3), {"hex": {"split": "never"}}),
    ("flange_keep_valence5", "tests/data/hex/flange.obj", None, {"hex": {"valence_weight": 5, "sharp_angle": 40}}),
    ("ball_quad_keep_cancel_split", "tests/data/surface/ball_quad.obj", None, {"surface": {"cancel": "split"}}),
    ("ball_quad_keep_collapse_split", "tests/data/surface/ball_quad.obj", None, {"surface": {"cancel": "collapse_split"}}),
    ("lblock_tri_0.2_coarse_split", "tests/data/surface/lblock_tri.obj", uniform(0.2), {"surface": {"coarse": "split"}}),
    ("lblock_tri_0.2_coarse_pair", "tests/data/surface/lblock_tri.obj", uniform(0.2), {"surface": {"coarse": "pair"}}),
    ("cylinder_0.3_sparsify_always", "models/cylinder.obj", uniform(0.3), {"surface": {"sparsify": "always"}}),
    ("lblock_quad_0.3_sparsify_always", "tests/data/surface/lblock_quad.obj", uniform(0.3), {"surface": {"sparsify": "always"}}),
    ("notch_tri_0.3_no_merge", "tests/data/surface/notch_tri.obj", uniform(0.3),
     {"surface": {"merge": False, "uniform": False, "coarsen": False}}),
    ("boss_tri_0.3_remesh", "tests/data/surface/boss_tri.obj", uniform(0.3), {"surface": {"remesh": 2.5}}),
    ("boss_quad_0.2_exact", "tests/data/surface/boss_quad.obj", uniform(0.2), {"surface": {"sparsify_tolerance": 0}}),
    ("chamfer_quad_0.3_no_hex", "tests/data/surface/chamfer_quad.obj", uniform(0.3), {"hex": {"enabled": False}}),
    ("block_keep_prescribed", "models/block.obj", None, {"surface": {"modify": False}}),
    ("cylinder_keep_no_search", "models/cylinder.obj", None,
     {"hex": {"search_checks": 0, "lookahead_checks": 0, "smooth": False}}),
]

# (name, config relative to ROOT) run as they are, into the case's folder.
CONFIG_CASES_SMALL = [("config_shapes", "configs/shapes.json")]
CONFIG_CASES_FULL = CONFIG_CASES_SMALL + [("config_default", "configs/default.json"), ("config_graded", "configs/graded.json")]

# (name, file, mesh arguments): `hexcycle mesh`, its files and its --json summary.
MESH_CASES_SMALL = [("mesh_block_0.5", "models/block.obj", ["--size", "0.5"])]
MESH_CASES_FULL = MESH_CASES_SMALL + [
    ("mesh_cylinder_keep", "models/cylinder.obj", []),
    ("mesh_lblock_quad_input", "tests/data/surface/lblock_quad.obj", ["--input-density"]),
    ("mesh_notch_quad_0.3_pillow", "tests/data/surface/notch_quad.obj", ["--size", "0.3", "--set", "hex.pillow=always"]),
]


def cases(which):
    small = which == "small"
    jobs = JOB_CASES_SMALL if small else JOB_CASES_FULL
    configs = CONFIG_CASES_SMALL if small else CONFIG_CASES_FULL
    meshes = MESH_CASES_SMALL if small else MESH_CASES_FULL
    return [("job",) + c for c in jobs] + [("config",) + c for c in configs] + [("mesh",) + c for c in meshes]


def run_case(binary, out_root, case, small):
    kind, name = case[0], case[1]
    out = os.path.join(out_root, name)
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    if kind == "job":
        _, _, rel, density, stages = case
        job = {"name": name, "components": [{"name": "part", "file": os.path.join(ROOT, rel)}],
               "output": {"directory": out, "surface": ["obj"] if small else ["obj", "vtk"],
                          "hex": ["vtk"] if small else ["vtk", "vtu", "msh", "mesh"], "report": True, "pictures": True}}
        if density:
            job["density"] = density
        if stages:
            job["stages"] = stages
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "job.json")
            with open(path, "w") as f:
                json.dump(job, f)
            cmd = [binary, "-q", "run", path]
            p = subprocess.run(cmd, capture_output=True, text=True)
    elif kind == "config":
        cmd = [binary, "-q", "run", os.path.join(ROOT, case[2]), "-o", out]
        p = subprocess.run(cmd, capture_output=True, text=True)
    else:
        _, _, rel, args = case
        cmd = [binary, "-q", "mesh", os.path.join(ROOT, rel), "-o", os.path.join(out, "hex.vtk"),
               "--surface-out", os.path.join(out, "surface.obj"), "--json"] + args
        p = subprocess.run(cmd, capture_output=True, text=True)
        with open(os.path.join(out, "mesh.json"), "w") as f:
            f.write(p.stdout)
    with open(os.path.join(out, "exit_code"), "w") as f:
        f.write(f"{p.returncode}\n")
    return name, p.returncode


def without_seconds(value):
    if isinstance(value, dict):
        return {k: without_seconds(v) for k, v in value.items() if k != "seconds"}
    if isinstance(value, list):
        return [without_seconds(v) for v in value]
    return value


def normalised(path, root):
    """The file's content as compared: run times taken out, the case folder's path made relative."""
    with open(path, "rb") as f:
        data = f.read()
    base = os.path.basename(path)
    if base in ("report.json", "mesh.json"):
        text = data.decode()
        if not text.strip():
            return b""
        doc = without_seconds(json.loads(text))
        return json.dumps(doc, indent=1, sort_keys=True).replace(root, "<out>").replace(ROOT, "<root>").encode()
    if base == "report.html":
        return html_paths(data.decode(), root).encode()
    return data


def html_paths(text, folder):
    """report.html with the case folder and the source tree named as in the golden files; the
    page writes paths relative to its folder, so the source tree also appears as that relative path."""
    up = os.path.relpath(ROOT, folder)
    return text.replace(up + "/", "<root>/").replace(folder, "<out>").replace(ROOT, "<root>")


NUMBER = re.compile(rb"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def close(a, b, tolerance):
    """Equal texts up to numbers that differ by at most `tolerance` relative (absolute near 0)."""
    ta, tb = NUMBER.split(a), NUMBER.split(b)
    na, nb = NUMBER.findall(a), NUMBER.findall(b)
    if ta != tb or len(na) != len(nb):
        return False
    for x, y in zip(na, nb):
        if x == y:
            continue
        fx, fy = float(x), float(y)
        if abs(fx - fy) > tolerance * max(1.0, abs(fx), abs(fy)):
            return False
    return True


def diff(a, b, tolerance=None):
    problems = []
    for case in sorted(set(os.listdir(a)) | set(os.listdir(b))):
        da, db = os.path.join(a, case), os.path.join(b, case)
        if not os.path.isdir(da) or not os.path.isdir(db):
            problems.append(f"{case}: only in {'the first' if os.path.isdir(da) else 'the second'} tree")
            continue
        fa, fb = set(os.listdir(da)), set(os.listdir(db))
        if tolerance is not None:
            fa, fb = {f for f in fa if not f.endswith(".png")}, {f for f in fb if not f.endswith(".png")}
        for f in sorted(fa ^ fb):
            problems.append(f"{case}/{f}: only in {'the first' if f in fa else 'the second'} tree")
        for f in sorted(fa & fb):
            x, y = normalised(os.path.join(da, f), da), normalised(os.path.join(db, f), db)
            same = x == y if tolerance is None else close(x, y, tolerance)
            if not same:
                problems.append(f"{case}/{f}: differs")
    return problems


def run(binary, out, which, jobs, only):
    os.makedirs(out, exist_ok=True)
    todo = [c for c in cases(which) if not only or c[1] in only]
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        for name, code in pool.map(lambda c: run_case(binary, out, c, which == "small"), todo):
            print(f"{name}: exit {code}", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run")
    r.add_argument("--bin", required=True)
    r.add_argument("--out", required=True)
    r.add_argument("--set", choices=["small", "full"], default="small")
    r.add_argument("-j", type=int, default=2)
    r.add_argument("--only", nargs="*", default=[])
    d = sub.add_parser("diff")
    d.add_argument("a")
    d.add_argument("b")
    d.add_argument("--tolerance", type=float)
    for name in ("record", "check"):
        c = sub.add_parser(name)
        c.add_argument("--bin", required=True)
        c.add_argument("--golden", required=True)
    args = ap.parse_args()
    if args.command == "run":
        run(os.path.abspath(args.bin), os.path.abspath(args.out), args.set, args.j, args.only)
        return 0
    if args.command == "record":
        golden = os.path.abspath(args.golden)
        shutil.rmtree(golden, ignore_errors=True)
        # Run outside the tree, as the comparison does, then keep the files with their paths
        # named as the comparison names them, so that they hold wherever the tree is.
        with tempfile.TemporaryDirectory() as tmp:
            run(os.path.abspath(args.bin), tmp, "small", 2, [])
            for folder, _, files in os.walk(tmp):
                target = os.path.join(golden, os.path.relpath(folder, tmp))
                os.makedirs(target, exist_ok=True)
                for f in files:
                    if f.endswith(".png"):
                        continue
                    path = os.path.join(folder, f)
                    if f == "report.html":
                        with open(path) as fh:
                            text = html_paths(fh.read(), folder)
                    elif f in ("report.json", "mesh.json"):
                        with open(path) as fh:
                            text = fh.read().replace(folder, "<out>").replace(ROOT, "<root>")
                    else:
                        shutil.copyfile(path, os.path.join(target, f))
                        continue
                    with open(os.path.join(target, f), "w") as fh:
                        fh.write(text)
        return 0
    if args.command == "diff":
        problems = diff(args.a, args.b, args.tolerance)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            run(os.path.abspath(args.bin), tmp, "small", 2, [])
            problems = diff(args.golden, tmp, 1e-9)
    for p in problems:
        print(p)
    print("same" if not problems else f"{len(problems)} differences")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
