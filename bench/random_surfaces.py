#!/usr/bin/env python3
"""Random closed quad surfaces whose chords are simple, meshed by `hexcycle mesh` at their density:

  sphere   a random triangulation of the sphere (a cubed sphere of n x n quads per side, each quad
           cut along a random diagonal, then random edge flips that keep every vertex in at least
           four triangles), each triangle split into three quads at its centre and edge midpoints
           (points on the unit sphere);
  polycube the boundary of a random face-connected set of unit cubes grown from one cube, kept
           when it is a 2-manifold of genus 0 (each grid quad split into k x k quads).

  python3 bench/random_surfaces.py [--kind sphere|polycube|both] [--seeds 1-20] [--n 2]
      [--cubes 6] [--k 2] [--bin build/hexcycle] [--timeout S] [--keep DIR] [--json OUT]

Prints one line per surface (quads, hexes, smallest / mean scaled Jacobian, seconds, or why it
failed) and a summary: how many meshed. Runs one at a time. Deterministic per seed.
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def cubed_sphere_tris(n, rng):
    """Triangles of a cubed sphere with n x n quads per side, each cut along a random diagonal."""
    index, pts = {}, []

    def point(c):
        if c not in index:
            index[c] = len(pts)
            x, y, z = (2.0 * t / n - 1.0 for t in c)
            r = math.sqrt(x * x + y * y + z * z)
            pts.append((x / r, y / r, z / r))
        return index[c]

    tris = []
    for axis in range(3):
        for side in (0, n):
            for i in range(n):
                for j in range(n):
                    quad = []
                    for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        c = [0, 0, 0]
                        c[axis] = side
                        c[(axis + 1) % 3] = i + di
                        c[(axis + 2) % 3] = j + dj
                        quad.append(point(tuple(c)))
                    if side == 0:
                        quad.reverse()
                    a, b, cc, d = quad
                    if rng.random() < 0.5:
                        tris += [(a, b, cc), (a, cc, d)]
                    else:
                        tris += [(a, b, d), (b, cc, d)]
    return pts, tris


def random_flips(pts, tris, flips, rng):
    """Random edge flips; a flip is refused when a vertex would drop below 4 triangles, when the
    new edge exists already, or when it would fold the surface (new triangles facing inward)."""
    tris = [list(t) for t in tris]

    def normal_ok(t):
        a, b, c = (pts[i] for i in t)
        u = [b[k] - a[k] for k in range(3)]
        v = [c[k] - a[k] for k in range(3)]
        nrm = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        centre = [a[k] + b[k] + c[k] for k in range(3)]
        return sum(nrm[k] * centre[k] for k in range(3)) > 1e-9

    for _ in range(flips):
        edges = {}
        for ti, t in enumerate(tris):
            for k in range(3):
                edges[(t[k], t[(k + 1) % 3])] = ti
        degree = {}
        for t in tris:
            for v in t:
                degree[v] = degree.get(v, 0) + 1
        (a, b), t0 = sorted(edges.items())[rng.randrange(len(edges))]
        t1 = edges[(b, a)]
        c = next(v for v in tris[t0] if v not in (a, b))
        d = next(v for v in tris[t1] if v not in (a, b))
        if degree[a] <= 4 or degree[b] <= 4 or (c, d) in edges or (d, c) in edges:
            continue
        n0, n1 = [c, d, b], [d, c, a]  # (a, b, c) and (b, a, d) become (c, d, b) and (d, c, a)
        if not (normal_ok(n0) and normal_ok(n1)):
            continue
        tris[t0], tris[t1] = n0, n1
    return [tuple(t) for t in tris]


def split_in_three(pts, tris):
    """Each triangle into three quads (centre, edge midpoints), points on the unit sphere."""
    pts = list(pts)
    mid = {}

    def on_sphere(p):
        r = math.sqrt(sum(x * x for x in p))
        return tuple(x / r for x in p)

    def midpoint(a, b):
        key = (min(a, b), max(a, b))
        if key not in mid:
            mid[key] = len(pts)
            pts.append(on_sphere([(pts[a][k] + pts[b][k]) / 2 for k in range(3)]))
        return mid[key]

    quads = []
    for a, b, c in tris:
        centre = len(pts)
        pts.append(on_sphere([(pts[a][k] + pts[b][k] + pts[c][k]) / 3 for k in range(3)]))
        mab, mbc, mca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
        quads += [(a, mab, centre, mca), (b, mbc, centre, mab), (c, mca, centre, mbc)]
    return pts, quads


def random_sphere(seed, n):
    rng = random.Random(seed)
    pts, tris = cubed_sphere_tris(n, rng)
    tris = random_flips(pts, tris, 3 * len(tris), rng)
    return split_in_three(pts, tris)


def random_polycube(seed, cubes, k):
    """Boundary quads of a random polycube of `cubes` unit cubes, each grid quad split k x k;
    None when the boundary is not a 2-manifold of genus 0."""
    rng = random.Random(seed)
    cells = {(0, 0, 0)}
    steps = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    while len(cells) < cubes:
        x, y, z = sorted(cells)[rng.randrange(len(cells))]
        dx, dy, dz = steps[rng.randrange(6)]
        cells.add((x + dx, y + dy, z + dz))
    index, pts, quads = {}, [], []

    def point(c):
        if c not in index:
            index[c] = len(pts)
            pts.append(tuple(float(t) / k for t in c))
        return index[c]

    for (x, y, z) in sorted(cells):
        for axis in range(3):
            for sign in (-1, 1):
                nb = [x, y, z]
                nb[axis] += sign
                if tuple(nb) in cells:
                    continue
                u, v = (axis + 1) % 3, (axis + 2) % 3
                for i in range(k):
                    for j in range(k):
                        quad = []
                        for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                            c = [k * x, k * y, k * z]
                            c[axis] += k if sign > 0 else 0
                            c[u] += i + di
                            c[v] += j + dj
                            quad.append(point(tuple(c)))
                        if sign < 0:
                            quad.reverse()
                        quads.append(tuple(quad))
    # 2-manifold: every edge in exactly two quads, every vertex's quads one fan; genus 0: V - E + F = 2.
    edges = {}
    for q in quads:
        for i in range(4):
            e = (q[i], q[(i + 1) % 4])
            if e in edges:
                return None
            edges[e] = q
    if any((b, a) not in edges for (a, b) in edges):
        return None
    around = {}
    for (a, b) in edges:
        around.setdefault(a, []).append(b)
    nxt = {}
    for q in quads:
        for i in range(4):
            # at q[i], rotating from the edge to q[i+1] to the edge to q[i-1]
            nxt[(q[i], q[(i + 1) % 4])] = q[(i + 3) % 4]
    for v, out in around.items():
        start, w, seen = out[0], out[0], 0
        while True:
            w = nxt[(v, w)]
            seen += 1
            if w == start or seen > len(out):
                break
        if seen != len(out):
            return None
    if len(pts) - len(edges) // 2 + len(quads) != 2:
        return None
    return pts, quads


def write_obj(path, pts, quads):
    with open(path, "w") as f:
        for p in pts:
            f.write("v %.17g %.17g %.17g\n" % p)
        for q in quads:
            f.write("f " + " ".join(str(i + 1) for i in q) + "\n")


def seeds_of(text):
    out = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kind", default="both", choices=["sphere", "polycube", "both"])
    ap.add_argument("--seeds", default="1-20")
    ap.add_argument("--n", type=int, default=2, help="sphere: cubed sphere resolution before the flips")
    ap.add_argument("--cubes", type=int, default=6, help="polycube: unit cubes")
    ap.add_argument("--k", type=int, default=2, help="polycube: quads per cube side")
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "hexcycle"))
    ap.add_argument("--timeout", type=float, default=300)
    ap.add_argument("--set", action="append", default=[], help="a stage option, as hexcycle mesh --set")
    ap.add_argument("--keep", help="write the surfaces into this directory")
    ap.add_argument("--json", help="write every run's figures to this file")
    args = ap.parse_args()
    kinds = ["sphere", "polycube"] if args.kind == "both" else [args.kind]
    out_dir = args.keep or tempfile.mkdtemp(prefix="hexcycle_random_")
    os.makedirs(out_dir, exist_ok=True)
    results, tried = {}, 0
    for kind in kinds:
        for seed in seeds_of(args.seeds):
            surf = random_sphere(seed, args.n) if kind == "sphere" else random_polycube(seed, args.cubes, args.k)
            name = f"{kind}{seed}"
            if surf is None:
                print(f"{name:12s} not a genus-0 2-manifold, skipped", flush=True)
                continue
            tried += 1
            path = os.path.join(out_dir, name + ".obj")
            write_obj(path, *surf)
            cmd = [args.bin, "-q", "mesh", path, "--json"]
            for s in args.set:
                cmd += ["--set", s]
            t0 = time.monotonic()
            try:
                p = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout)
                wall = time.monotonic() - t0
                d = json.loads(p.stdout) if p.stdout.strip() else {}
            except subprocess.TimeoutExpired:
                wall, p, d = args.timeout, None, {}
            q = d.get("quality", {})
            c = (d.get("components") or [{}])[0]
            r = {"quads": len(surf[1]), "seconds": wall, "status": "timeout" if p is None else c.get("status", "error")}
            if p is not None and p.returncode == 0:
                r.update(hexes=d["hexes"], min_sj=q["min_scaled_jacobian"], mean_sj=q["avg_scaled_jacobian"],
                         inverted=q["inverted"])
                print(f"{name:12s} quads {r['quads']:5d} hexes {r['hexes']:6d} SJ {r['min_sj']:.3f} / {r['mean_sj']:.2f} "
                      f"{wall:6.1f} s", flush=True)
            else:
                why = c.get("failure", {}).get("reason") or c.get("hex", {}).get("reason") or (
                    p.stderr.strip().splitlines()[-1] if p is not None and p.stderr.strip() else r["status"])
                r["why"] = why
                print(f"{name:12s} quads {r['quads']:5d} FAILED {wall:6.1f} s: {why[:300]}", flush=True)
            results[name] = r
    meshed = [r for r in results.values() if "hexes" in r]
    line = f"surfaces {tried} meshed {len(meshed)} inverted {sum(r['inverted'] for r in meshed)}"
    if meshed:
        line += (f" mean min SJ {sum(r['min_sj'] for r in meshed) / len(meshed):.3f}"
                 f" mean SJ {sum(r['mean_sj'] for r in meshed) / len(meshed):.3f}"
                 f" seconds {sum(r['seconds'] for r in results.values()):.0f}")
    print(line)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1, sort_keys=True)
    return 0 if len(meshed) == tried else 1


if __name__ == "__main__":
    sys.exit(main())
