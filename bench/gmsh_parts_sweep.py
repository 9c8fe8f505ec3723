#!/usr/bin/env python3
"""The 40 part/size runs of the README: `hexcycle mesh` on the bundled Gmsh parts
(tests/data/surface/{boss,notch,chamfer,lblock,ball}_{quad,tri}.obj) at sizes 0.3, 0.2, 0.15
and 0.1, two at a time. Prints one line per run (quads, median edge length / target, fraction
within 0.8-1.25, mean |log(length / target)|, the coarse mesh used; with --hex the hexes and
the smallest / mean scaled Jacobian) and a summary line.

  python3 bench/gmsh_parts_sweep.py [--hex] [--peer] [--set STAGE.KEY=VALUE ...] [--sizes 0.3,0.2]
      [--timeout S] [--bin build/hexcycle] [--json OUT.json] [FILE ...]

Without --hex the hex stage is off (surface only: seconds). With it the whole sweep takes
about 10 minutes on 2 cores. A run past --timeout seconds (default 600) counts as failed.

With --peer, Gmsh meshes each part's CAD model at each size as an all-quad surface
(bench/gmsh_quad_peer.py: its three all-quad ways at 1, 1.5, 2 and 3 x the size, the best fit
kept), and each line and the summary add its figures and the ratios of mean |log| and of
quads, ours / Gmsh's. Gmsh's quads have self-crossing chords (no hex mesh of ours follows
from them), so it is the peer for the fit to the size, not for the whole stage. With --hex too,
Gmsh also meshes each solid as hexahedra split from tetrahedra at 2 x the size (its all-hex
route), and the hex figures of both are compared.
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PARTS = [f"{p}_{k}" for p in ("boss", "notch", "chamfer", "lblock", "ball") for k in ("quad", "tri")]


def failure(p):
    """Why a finished subprocess failed: the last line of its stderr, else its exit status."""
    return (p.stderr.strip().splitlines() or ["exit %d" % p.returncode])[-1]


def run_timed(cmd, timeout):
    """subprocess.run(cmd) and the child's CPU seconds (user + system, from wait4): on a shared
    machine the wall time says more about the other jobs than about this one."""
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out = {}

    def drain(name, pipe):
        out[name] = pipe.read()

    readers = [threading.Thread(target=drain, args=(n, f)) for n, f in (("out", proc.stdout), ("err", proc.stderr))]
    for r in readers:
        r.start()
    timer = threading.Timer(timeout, proc.kill)
    timer.start()
    _, status, usage = os.wait4(proc.pid, 0)
    timer.cancel()
    for r in readers:
        r.join()
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode == -9:
        raise subprocess.TimeoutExpired(cmd, timeout)
    return (subprocess.CompletedProcess(cmd, proc.returncode, out["out"].decode(), out["err"].decode()),
            usage.ru_utime + usage.ru_stime)


def run_one(args, path, size):
    cmd = [args.bin, "mesh", path, "--size", str(size), "--json"]
    if not args.hex:
        cmd += ["--set", "hex.enabled=false"]
    for s in args.set:
        cmd += ["--set", s]
    t0 = time.monotonic()
    try:
        p, cpu = run_timed(cmd, args.timeout)
    except subprocess.TimeoutExpired:
        return None, "timeout"
    if p.returncode != 0:
        return None, failure(p)
    d = json.loads(p.stdout)
    c = d["components"][0]
    s = c.get("surface", {})
    e = s.get("edge_length_over_target", {})
    q = d.get("quality", {})
    h = c.get("hex", {})
    return {
        "quads": c.get("quads"),
        "median": e.get("median"),
        "in_band": e.get("in_band"),
        "mean_abs_log": e.get("mean_abs_log"),
        "coarse": s.get("coarse", {}).get("used", "-"),
        "uniform": s.get("refine", {}).get("uniform", {}).get("used", False),
        "hexes": d.get("hexes"),
        "min_sj": q.get("min_scaled_jacobian"),
        "mean_sj": q.get("avg_scaled_jacobian"),
        "mean_condition": q.get("avg_condition"),
        "seconds": sum(d.get("seconds", {}).values()),
        "wall_seconds": time.monotonic() - t0,
        "cpu_seconds": cpu,
        "stage_seconds": d.get("seconds", {}),
        "ladder": {k: h[k] for k in ("pillow", "splits", "valence_retry", "valence_quality_retry", "lemma5_retry",
                                     "split_failure") if k in h},
    }, None


def cad_part(path):
    """The CAD part a bundled surface was made from: boss_quad.obj -> boss."""
    return os.path.basename(path).rsplit(".", 1)[0].rsplit("_", 1)[0]


def run_peer(args, part, size):
    """Gmsh's best all-quad fit for one part and size (bench/gmsh_quad_peer.py), with its hexes
    under "hex" when --hex; None when it fails."""
    script = os.path.join(ROOT, "bench", "gmsh_quad_peer.py")
    cmd = ["/usr/bin/python3", script, part, str(size)] + (["--hex", "--bin", args.bin] if args.hex else [])
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        print(f"peer {part} {size} failed: {failure(p)}", file=sys.stderr)
        return None
    rows = [json.loads(line) for line in p.stdout.strip().splitlines()]
    best = rows[-1]["best"]
    if best is not None and args.hex:
        best["hex"] = next((r["hex"] for r in rows if "hex" in r), None)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="*", help="surface files (default: the 10 Gmsh parts)")
    ap.add_argument("--hex", action="store_true", help="run the hex stage too")
    ap.add_argument("--peer", action="store_true", help="compare with Gmsh's all-quad surfaces (python3-gmsh)")
    ap.add_argument("--set", action="append", default=[], help="a stage option, as hexcycle mesh --set")
    ap.add_argument("--sizes", default="0.3,0.2,0.15,0.1")
    ap.add_argument("--timeout", type=float, default=600)
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "hexcycle"))
    ap.add_argument("--json", help="write every run's figures to this file")
    args = ap.parse_args()
    files = args.files or [os.path.join(ROOT, "tests", "data", "surface", p + ".obj") for p in PARTS]
    runs = [(f, float(h)) for f in files for h in args.sizes.split(",")]
    results, peers = {}, {}
    if args.peer:
        cad = sorted({(cad_part(f), h) for f, h in runs})
        with concurrent.futures.ThreadPoolExecutor(2) as pool:
            peers = dict(zip(cad, pool.map(lambda a: run_peer(args, *a), cad)))
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        for (f, h), (r, err) in zip(runs, pool.map(lambda a: run_one(args, *a), runs)):
            name = os.path.basename(f).rsplit(".", 1)[0]
            results[f"{name} {h}"] = r
            if r is None:
                print(f"{name:14s} {h:5} FAILED: {err}", flush=True)
                continue
            line = (f"{name:14s} {h:5} quads {r['quads']:6d} median {r['median']:.3f} in-band {r['in_band']:.3f} "
                    f"mean|log| {r['mean_abs_log']:.3f} coarse {r['coarse']:6s} uniform {'yes' if r['uniform'] else 'no ':3s}")
            peer = peers.get((cad_part(f), h))
            if peer:
                r["peer"] = peer
                line += (f" | gmsh quads {peer['quads']:6d} median {peer['median']:.3f} in-band {peer['in_band']:.3f} "
                         f"mean|log| {peer['mean_abs_log']:.3f} (alg {peer['alg']}, {peer['factor']:g} x)")
            if args.hex:
                line += f" hexes {r['hexes']:6d} SJ {r['min_sj']:.3f} / {r['mean_sj']:.2f} {r['seconds']:6.1f} s cpu {r['cpu_seconds']:6.1f} s"
                ph = (peer or {}).get("hex") or {}
                if "hexes" in ph:
                    line += f" | gmsh hexes {ph['hexes']:6d} SJ {ph['min_sj']:.3f} / {ph['mean_sj']:.2f}"
            print(line, flush=True)
    ok = [r for r in results.values() if r]
    summary = (f"runs {len(results)} failed {len(results) - len(ok)} medians<0.8 {sum(r['median'] < 0.8 for r in ok)} "
               f"mean in-band {sum(r['in_band'] for r in ok) / max(1, len(ok)):.3f} "
               f"sum mean|log| {sum(r['mean_abs_log'] for r in ok):.2f} quads {sum(r['quads'] for r in ok)}")
    if args.hex and ok:
        summary += (f" hexes {sum(r['hexes'] for r in ok)} mean min SJ {sum(r['min_sj'] for r in ok) / len(ok):.4f} "
                    f"min SJ<0.05 {sum(r['min_sj'] < 0.05 for r in ok)} seconds {sum(r['seconds'] for r in ok):.0f} "
                    f"mean SJ {sum(r['mean_sj'] for r in ok) / len(ok):.3f} "
                    f"mean kappa {sum(r['mean_condition'] for r in ok) / len(ok):.2f} "
                    f"wall {sum(r['wall_seconds'] for r in ok):.0f} max wall {max(r['wall_seconds'] for r in ok):.0f} "
                    f"cpu {sum(r['cpu_seconds'] or 0 for r in ok):.0f} max cpu {max(r['cpu_seconds'] or 0 for r in ok):.0f}")
    compared = [r for r in ok if r.get("peer")]
    if compared:
        g = [r["peer"] for r in compared]
        summary += (f"\ngmsh ({len(g)} runs): medians<0.8 {sum(p['median'] < 0.8 for p in g)} "
                    f"mean in-band {sum(p['in_band'] for p in g) / len(g):.3f} "
                    f"sum mean|log| {sum(p['mean_abs_log'] for p in g):.2f} quads {sum(p['quads'] for p in g)}; "
                    f"ours / gmsh: sum mean|log| {sum(r['mean_abs_log'] for r in compared) / sum(p['mean_abs_log'] for p in g):.2f} "
                    f"quads {sum(r['quads'] for r in compared) / sum(p['quads'] for p in g):.2f}")
        hexed = [r for r in compared if args.hex and "hexes" in (r["peer"].get("hex") or {})]
        if hexed:
            h = [r["peer"]["hex"] for r in hexed]
            summary += (f"\ngmsh hexes ({len(h)} runs): {sum(x['hexes'] for x in h)} mean min SJ "
                        f"{sum(x['min_sj'] for x in h) / len(h):.4f} min SJ<0.05 {sum(x['min_sj'] < 0.05 for x in h)} "
                        f"mean SJ {sum(x['mean_sj'] for x in h) / len(h):.3f}; ours on those runs: "
                        f"{sum(r['hexes'] for r in hexed)} mean min SJ {sum(r['min_sj'] for r in hexed) / len(h):.4f} "
                        f"min SJ<0.05 {sum(r['min_sj'] < 0.05 for r in hexed)} "
                        f"mean SJ {sum(r['mean_sj'] for r in hexed) / len(h):.3f}")
    print(summary)
    if args.json:
        with open(args.json, "w") as out:
            json.dump(results, out, indent=1, sort_keys=True)
    return 0 if len(ok) == len(results) else 1


if __name__ == "__main__":
    sys.exit(main())
