#!/usr/bin/env python3
"""Tests of `hexcycle batch` and `hexcycle compare` through the executable (ctest runs each case).

  batch_test.py BIN ROOT WORK CASE
      CASE: shards  (--shard 1/3, 2/3, 3/3 merged == unsharded == -j 2, byte for byte, on 20 models)
            kill    (SIGKILL 3-5 times at random moments, --resume each time: the same outputs, no temporaries)
            errors  (no models, shard 4/3, an unreadable directory, bad flags: exit 2, nothing written)
            failures (a bad file, --time-limit and a crashed child: recorded with reason and stage, exit 1)
            slurm   (tools/slurm/batch.sbatch with the SLURM variables set by hand, then its merge)
            compare (a perturbed coordinate, hex and report key are found; a rerun compares equal)
            golden  (a batch of tests/golden's models compared with tests/golden by `hexcycle compare`)
  batch_test.py BIN ROOT WORK record-golden
      writes tests/golden again (after a change meant to alter its outputs)
"""
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time

BIN, ROOT, WORK, CASE = (sys.argv[1:5] + [None] * 4)[:4]
FAILURES = []


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAILED:", what, flush=True)


def run(args, cwd=None, env=None, **kw):
    p = subprocess.run([BIN] + args, cwd=cwd, env=env, capture_output=True, text=True, **kw)
    return p


def fresh(path):
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    return path


def make_models(dest):
    """Twenty small models: the bundled ones, the tests/data box in four formats (one folder each) and shapes."""
    fresh(dest)
    picks = {
        "bundled": ["models/block.obj", "models/cylinder.obj", "models/ball.obj"],
        "io": ["tests/data/io/box_1x1x1.%s" % e for e in ("obj", "off", "vtk", "msh")],
    }
    for folder, files in picks.items():
        for k, f in enumerate(files):
            sub = os.path.join(dest, folder, str(k) if folder == "io" else "")
            os.makedirs(sub, exist_ok=True)
            shutil.copy(os.path.join(ROOT, f), sub)
    shapes = os.path.join(dest, "shapes")
    os.makedirs(shapes)
    specs = [("box", ["-n", "1", "-s", "1"]), ("box", ["-n", "2", "1", "1", "-s", "2", "1", "1"]),
             ("box", ["-n", "1", "2", "2", "-s", "1"]), ("box", ["-n", "2", "-s", "1"]),
             ("box", ["-n", "3", "1", "1", "-s", "3", "1", "1"]), ("box", ["-n", "1", "1", "3", "-s", "1", "1", "2"]),
             ("sphere", ["-n", "2", "-s", "1"]), ("cylinder", ["-n", "2", "1", "2", "-s", "1", "2"]),
             ("box", ["-n", "2", "2", "1", "-s", "1"]), ("sphere", ["-n", "3", "-s", "1"]),
             ("box", ["-n", "3", "-s", "1"]), ("cylinder", ["-n", "3", "1", "2", "-s", "1", "2"]),
             ("sphere", ["-n", "1", "-s", "2"])]
    for k, (shape, args) in enumerate(specs):
        p = run(["-q", "shape", shape] + args + ["-o", os.path.join(shapes, "%s_%d.obj" % (shape, k))])
        assert p.returncode == 0, p.stderr
    count = sum(len(fs) for _, _, fs in os.walk(dest))
    assert count == 20, count
    return dest


def base_job(work):
    path = os.path.join(work, "base.json")
    with open(path, "w") as f:
        json.dump({"output": {"pictures": False, "hex": ["vtk"], "surface": ["obj"]}}, f)
    return path


def without_measured(data):
    """A record or summary without its "measured" objects (seconds, memory: the part runs differ in)."""
    return json.loads(data, object_hook=lambda d: {k: v for k, v in d.items() if k != "measured"})


def tree(root, skip_shard_summaries=True):
    """Every file under root: bytes, with records and summaries read without their measured part."""
    out = {}
    for folder, _, files in os.walk(root):
        for f in files:
            path = os.path.join(folder, f)
            rel = os.path.relpath(path, root)
            if skip_shard_summaries and f.startswith("batch-") and f.endswith(".json"):
                continue
            with open(path, "rb") as fh:
                data = fh.read()
            if f in ("record.json", "batch.json") or (f.startswith("batch-") and f.endswith(".json")):
                data = json.dumps(without_measured(data), indent=1).encode()
            out[rel] = data
    return out


def same_trees(a, b, what):
    ta, tb = tree(a), tree(b)
    only = sorted(set(ta) ^ set(tb))
    differ = sorted(k for k in set(ta) & set(tb) if ta[k] != tb[k])
    check(not only and not differ, "%s: files only on one side %s, differing %s" % (what, only[:5], differ[:5]))
    return ta


def batch_args(models, job, extra=()):
    return ["batch", models, "-o", "out", "--job", job] + list(extra)


def case_shards():
    work = fresh(os.path.join(WORK, "shards"))
    models = make_models(os.path.join(work, "models"))
    job = base_job(work)
    full, shards, par = (fresh(os.path.join(work, d)) for d in ("full", "sharded", "j2"))
    t0 = time.time()
    p = run(batch_args(models, job), cwd=full)
    print("unsharded: exit %d, %.1f s" % (p.returncode, time.time() - t0), flush=True)
    check(p.returncode == 0, "unsharded batch exit %d: %s" % (p.returncode, p.stderr[-2000:]))
    summary = json.load(open(os.path.join(full, "out", "batch.json")))
    check(len(summary["models"]) == 20 and summary["counts"].get("meshed") == 20, "20 models meshed: %s" % summary["counts"])
    names = [m["model"] for m in summary["models"]]
    check(names == sorted(names), "models in sorted order")
    check("bundled/ball" in names and "io/0/box_1x1x1" in names and "shapes/box_0" in names, "names relative to INPUT: %s" % names)
    for k in (1, 2, 3):
        p = run(batch_args(models, job, ["--shard", "%d/3" % k]), cwd=shards)
        check(p.returncode == 0, "shard %d/3 exit %d: %s" % (k, p.returncode, p.stderr[-2000:]))
        check(os.path.exists(os.path.join(shards, "out", "batch-%d-of-3.json" % k)), "batch-%d-of-3.json written" % k)
    check(not os.path.exists(os.path.join(shards, "out", "batch.json")), "no batch.json before the merge")
    p = run(["batch", "--merge", "out"], cwd=shards)
    check(p.returncode == 0, "merge exit %d: %s" % (p.returncode, p.stderr))
    same_trees(os.path.join(full, "out"), os.path.join(shards, "out"), "shards merged vs unsharded")
    p = run(batch_args(models, job, ["-j", "2"]), cwd=par)
    check(p.returncode == 0, "-j 2 exit %d" % p.returncode)
    same_trees(os.path.join(full, "out"), os.path.join(par, "out"), "-j 2 vs -j 1")
    rec = json.load(open(os.path.join(full, "out", "bundled", "block", "record.json")))
    for key in ("input_hash", "options_hash", "hexcycle_version", "status", "quads", "hexes", "quality", "outputs"):
        check(key in rec, "record has %s" % key)
    check(rec["measured"]["peak_memory_kib"] > 0 and rec["measured"]["seconds"] >= 0, "record measures memory and time")
    # --resume keeps every model of a finished run; a changed input is redone.
    p = run(batch_args(models, job, ["--resume"]), cwd=full)
    check(p.returncode == 0 and "20 kept" in p.stderr, "resume keeps all 20: %s" % p.stderr[-500:])
    with open(os.path.join(models, "shapes", "box_0.obj"), "a") as f:
        f.write("# touched\n")
    p = run(batch_args(models, job, ["--resume"]), cwd=full)
    check(p.returncode == 0 and "19 kept" in p.stderr, "resume redoes the changed model: %s" % p.stderr[-500:])


def case_kill():
    work = fresh(os.path.join(WORK, "kill"))
    models = os.path.join(work, "models")
    fresh(models)
    for f in ("models/block.obj", "models/cylinder.obj", "models/ball.obj", "tests/data/surface/ball_quad.obj",
              "tests/data/io/box_1x1x1.obj"):
        shutil.copy(os.path.join(ROOT, f), models)
    for k, n in enumerate(("1", "2", "3")):
        run(["-q", "shape", "box", "-n", n, "-s", "1", "-o", os.path.join(models, "box%d.obj" % k)])
    job = os.path.join(work, "base.json")
    with open(job, "w") as f:  # pictures on: more files written, more moments to be killed in
        json.dump({"output": {"hex": ["vtk", "msh"], "surface": ["obj"]}}, f)
    ref, killed = fresh(os.path.join(work, "ref")), fresh(os.path.join(work, "killed"))
    t0 = time.time()
    p = run(batch_args(models, job), cwd=ref)
    full_time = time.time() - t0
    check(p.returncode == 0, "reference batch exit %d: %s" % (p.returncode, p.stderr[-1000:]))
    rng = random.Random(int(os.environ.get("HEXCYCLE_KILL_SEED", "29")))
    kills = 0
    for attempt in range(10):  # until killed 5 times, or a run ends before its kill
        jobs = "2" if attempt % 2 else "1"
        proc = subprocess.Popen([BIN] + batch_args(models, job, ["-j", jobs, "--resume"]), cwd=killed,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(rng.uniform(0.05, max(0.1, 0.2 * full_time)))  # 5 kills stop before the work is done
        if proc.poll() is not None:
            break
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        kills += 1
        if kills == 5:
            break
    time.sleep(0.2)  # the children follow their parent (PR_SET_PDEATHSIG)
    p = run(batch_args(models, job, ["--resume"]), cwd=killed)
    print("killed %d times; the last run: %s" % (kills, p.stderr.strip().splitlines()[-1:]), flush=True)
    check(kills >= 3, "killed at least 3 times (%d)" % kills)
    check(p.returncode == 0, "resumed batch exit %d" % p.returncode)
    same_trees(os.path.join(ref, "out"), os.path.join(killed, "out"), "killed and resumed vs uninterrupted")
    left = [os.path.join(d, f) for d, _, fs in os.walk(killed) for f in fs if ".tmp." in f]
    check(not left, "no temporaries left: %s" % left[:5])


def case_errors():
    work = fresh(os.path.join(WORK, "errors"))
    empty = fresh(os.path.join(work, "empty"))
    with open(os.path.join(empty, "notes.txt"), "w") as f:
        f.write("no surface here\n")
    one = os.path.join(ROOT, "models", "block.obj")
    cases = [
        (["batch", empty, "-o", "o1"], "no models found"),
        (["batch", os.path.join(work, "missing"), "-o", "o2"], "no such file"),
        (["batch", one, "-o", "o3", "--shard", "4/3"], "K must be between 1 and N"),
        (["batch", one, "-o", "o4", "--shard", "x"], "expected K/N"),
        (["batch", os.path.join(empty, "*.obj"), "-o", "o5"], "no surface file matches"),
        (["batch", one, "-o", "o6", "--set", "hex.pilow=never"], "unknown key"),
        (["batch", one, "-o", "o7", "--job", os.path.join(work, "nojob.json")], "cannot open"),
        (["batch", "-o", "o8"], "at least one INPUT"),
        (["batch", "--merge", empty], "no shard summaries"),
    ]
    for args, message in cases:
        p = run(args, cwd=work)
        check(p.returncode == 2 and message in p.stderr, "%s: exit %d, %r" % (" ".join(args[1:3]), p.returncode, p.stderr))
    env = dict(os.environ, SLURM_ARRAY_TASK_ID="4", SLURM_ARRAY_TASK_COUNT="3")
    p = run(["batch", one, "-o", "o9"], cwd=work, env=env)
    check(p.returncode == 2 and "4/3" in p.stderr, "SLURM task 4 of 3: exit %d %r" % (p.returncode, p.stderr))
    # An unreadable directory: as root, run as nobody (root reads every directory).
    locked = fresh(os.path.join(work, "locked"))
    os.makedirs(os.path.join(locked, "inner"))
    shutil.copy(one, locked)
    os.chmod(os.path.join(locked, "inner"), 0)
    prefix = []
    if os.geteuid() == 0:
        prefix = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"] if shutil.which("setpriv") else None
        os.chmod(work, 0o777)
    if prefix is None:
        print("skipped the unreadable directory: running as root without setpriv")
    else:
        p = subprocess.run(prefix + [BIN, "batch", locked, "-o", "o10"], cwd=work, capture_output=True, text=True)
        check(p.returncode == 2 and "cannot read directory" in p.stderr, "unreadable: exit %d %r" % (p.returncode, p.stderr))
    os.chmod(os.path.join(locked, "inner"), 0o755)
    written = sorted(f for f in os.listdir(work) if f.startswith("o"))
    check(not written, "nothing written on bad input: %s" % written)


def case_failures():
    work = fresh(os.path.join(WORK, "failures"))
    models = fresh(os.path.join(work, "models"))
    shutil.copy(os.path.join(ROOT, "models", "block.obj"), models)
    with open(os.path.join(models, "open.obj"), "w") as f:  # one quad: an open surface
        f.write("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    shutil.copy(os.path.join(ROOT, "tests", "data", "surface", "lblock_quad.obj"), os.path.join(models, "slow.obj"))
    job = base_job(work)
    # slow.obj at size 0.03 takes far longer than the limit; block.obj at that size too, so both are cut.
    p = run(["batch", models, "-o", "out", "--job", job, "--time-limit", "1"], cwd=work)
    check(p.returncode == 1, "exit 1 with failed models (%d)" % p.returncode)
    s = json.load(open(os.path.join(work, "out", "batch.json")))
    by = {m["model"]: m for m in s["models"]}
    check(by["block"]["status"] == "meshed", "block meshed: %s" % by["block"])
    check(by["open"]["status"] == "bad input" and "boundary" in by["open"]["reason"],
          "open surface recorded with its reason: %s" % by["open"])
    p = run(["batch", os.path.join(models, "slow.obj"), "-o", "out2", "--job", job, "--size", "0.02", "--time-limit", "1"],
            cwd=work)
    check(p.returncode == 1, "timed out: exit 1 (%d)" % p.returncode)
    rec = json.load(open(os.path.join(work, "out2", "slow", "record.json")))
    check(rec["status"] == "timed out" and "time limit of 1 s" in rec["reason"] and rec.get("stage"),
          "time limit recorded with stage: %s" % rec)
    check(rec["measured"]["seconds"] < 5, "the model was stopped near its limit: %s" % rec["measured"])
    left = sorted(os.listdir(os.path.join(work, "out2", "slow")))
    check(left == ["record.json"], "a timed-out model keeps only its record: %s" % left)
    print("timed out in stage:", rec.get("stage"))
    # A model's process that crashes (here: SIGSEGV from outside) is recorded; the batch goes on.
    crash = fresh(os.path.join(work, "crash"))
    shutil.copy(os.path.join(ROOT, "tests", "data", "surface", "lblock_quad.obj"), os.path.join(crash, "a_slow.obj"))
    shutil.copy(os.path.join(ROOT, "models", "block.obj"), os.path.join(crash, "b_block.obj"))
    # (its stderr dropped: under ASan the child reports the SIGSEGV as a crash at wherever it was)
    proc = subprocess.Popen([BIN, "-q", "batch", crash, "-o", "out3", "--job", job], cwd=work,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    child = None
    for _ in range(200):
        time.sleep(0.05)
        kids = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
        if kids:
            child = int(kids[0])
            break
    check(child is not None, "the batch forked a child")
    if child is not None:
        time.sleep(0.5)
        os.kill(child, signal.SIGSEGV)
    code = proc.wait()
    s3 = {m["model"]: m for m in json.load(open(os.path.join(work, "out3", "batch.json")))["models"]}
    check(code == 1 and s3["a_slow"]["status"] == "crashed" and s3["a_slow"].get("stage"),
          "a crashed model is recorded with its stage: exit %d, %s" % (code, s3["a_slow"]))
    check(s3["b_block"]["status"] == "meshed", "the next model is meshed after a crash")
    print("crashed:", s3["a_slow"]["reason"], "in", s3["a_slow"]["stage"])


def case_slurm():
    work = fresh(os.path.join(WORK, "slurm"))
    models = fresh(os.path.join(work, "models"))
    for k, n in enumerate(("1", "2", "1 2 1", "2 1 1", "1 1 2")):
        run(["-q", "shape", "box", "-n"] + n.split() + ["-s", "1", "-o", os.path.join(models, "b%d.obj" % k)])
    job = base_job(work)
    script = os.path.join(ROOT, "tools", "slurm", "batch.sbatch")
    full = fresh(os.path.join(work, "full"))
    p = run(["batch", models, "-o", "out", "--job", job], cwd=full)
    check(p.returncode == 0, "unsharded exit %d" % p.returncode)
    arr = fresh(os.path.join(work, "array"))
    for task in (3, 5, 7):  # --array=3-7:2
        env = dict(os.environ, HEXCYCLE=BIN, SLURM_ARRAY_JOB_ID="1234", SLURM_ARRAY_TASK_ID=str(task), SLURM_ARRAY_TASK_MIN="3",
                   SLURM_ARRAY_TASK_MAX="7", SLURM_ARRAY_TASK_STEP="2", SLURM_ARRAY_TASK_COUNT="3", HEXCYCLE_NO_MERGE_JOB="1")
        p = subprocess.run(["bash", script, "out", models, "--job", job], cwd=arr, env=env, capture_output=True, text=True)
        check(p.returncode == 0, "task %d exit %d: %s" % (task, p.returncode, p.stderr[-1000:]))
        k = (task - 3) // 2 + 1
        check(os.path.exists(os.path.join(arr, "out", "batch-%d-of-3.json" % k)), "task %d wrote batch-%d-of-3.json" % (task, k))
    p = subprocess.run(["bash", script, "--merge", "out"], cwd=arr, env=dict(os.environ, HEXCYCLE=BIN), capture_output=True,
                       text=True)
    check(p.returncode == 0, "merge step exit %d: %s" % (p.returncode, p.stderr))
    same_trees(os.path.join(full, "out"), os.path.join(arr, "out"), "SLURM array merged vs unsharded")


def perturb_number(path, old, new):
    with open(path) as f:
        text = f.read()
    check(old in text, "%s holds %r" % (path, old))
    with open(path, "w") as f:
        f.write(text.replace(old, new, 1))


def case_compare():
    work = fresh(os.path.join(WORK, "compare"))
    models = fresh(os.path.join(work, "models"))
    run(["-q", "shape", "box", "-n", "2", "-s", "1", "-o", os.path.join(models, "box.obj")])
    shutil.copy(os.path.join(ROOT, "models", "block.obj"), models)
    job = base_job(work)
    for d in ("a", "b"):
        p = run(["batch", models, "-o", d, "--job", job, "--set", "hex.smooth=false"], cwd=work)
        check(p.returncode == 0, "batch %s exit %d" % (d, p.returncode))
    p = run(["compare", "a", "b"], cwd=work)
    check(p.returncode == 0 and p.stdout == "", "a rerun compares equal: %d %r" % (p.returncode, p.stdout))
    # One coordinate, one hex, one report key.
    hexfile = os.path.join(work, "b", "box", "box.hex.vtk")
    with open(hexfile) as f:
        lines = f.read().split("\n")
    pts = lines.index(next(l for l in lines if l.startswith("POINTS"))) + 1
    x = lines[pts + 3].split()
    lines[pts + 3] = " ".join([repr(float(x[0]) + 1e-3)] + x[1:])
    cells = lines.index(next(l for l in lines if l.startswith("CELLS"))) + 1
    c = lines[cells + 1].split()
    c[1], c[2] = c[2], c[1]
    lines[cells + 1] = " ".join(c)
    with open(hexfile, "w") as f:
        f.write("\n".join(lines))
    report = os.path.join(work, "b", "block", "report.json")
    r = json.load(open(report))
    r["components"][0]["quads"] += 1
    with open(report, "w") as f:
        json.dump(r, f, indent=2)
    p = run(["compare", "a", "b"], cwd=work)
    out = p.stdout
    print(out, flush=True)
    check(p.returncode == 1, "differences: exit 1 (%d)" % p.returncode)
    check("box/box.hex.vtk:point 3:" in out, "the moved point is listed")
    check("box/box.hex.vtk:hex 1:" in out, "the changed hex is listed")
    check("block/report.json:/components/0/quads:" in out, "the report key is listed")
    check(len(out.strip().splitlines()) == 3, "exactly three differences")
    # Within tolerance: a coordinate moved by 1e-3 passes with --atol 1e-2 (the hex and the key still differ).
    p = run(["compare", "a", "b", "--atol", "1e-2"], cwd=work)
    check("point 3" not in p.stdout and p.returncode == 1, "--atol admits the moved point")
    # Two files directly; timings ignored.
    ra, rb = os.path.join(work, "a", "box", "report.json"), os.path.join(work, "ra.json")
    d = json.load(open(ra))
    d["seconds"] = {"load": 123.0}
    json.dump(d, open(rb, "w"))
    p = run(["compare", ra, rb])
    check(p.returncode == 0, "seconds are ignored (%d %r)" % (p.returncode, p.stdout))
    for args in (["compare", "a", os.path.join(work, "missing")], ["compare", "a", ra], ["compare", ra, hexfile]):
        p = run(args, cwd=work)
        check(p.returncode == 2, "bad input exit 2: %s -> %d" % (args, p.returncode))
    os.remove(os.path.join(work, "b", "box", "box.surface.obj"))
    p = run(["compare", "a", "b"], cwd=work)
    check("box/box.surface.obj:file: only in A" in p.stdout, "a missing file is listed")


GOLDEN_INPUTS = ["models/block.obj", "models/cylinder.obj", "tests/data/io/box_1x1x1.off"]
GOLDEN_ARGS = ["--job", "tests/data/golden_batch.json"]


def case_golden(record=False):
    golden = os.path.join(ROOT, "tests", "golden")
    out = os.path.join("tests", "golden") if record else os.path.join(fresh(os.path.join(WORK, "golden")), "out")
    if record:
        shutil.rmtree(golden, ignore_errors=True)
    p = run(["batch"] + GOLDEN_INPUTS + ["-o", out] + GOLDEN_ARGS, cwd=ROOT)
    check(p.returncode == 0, "golden batch exit %d: %s" % (p.returncode, p.stderr[-1000:]))
    if record:
        return
    p = run(["compare", golden, out])
    print(p.stdout, end="")
    check(p.returncode == 0, "outputs equal tests/golden (exit %d); after a change meant to alter them: "
          "python3 tests/batch_test.py build/hexcycle . /tmp/golden record-golden" % p.returncode)


def main():
    if CASE is None:
        print(__doc__)
        return 2
    global BIN
    BIN = os.path.abspath(BIN)
    os.makedirs(WORK, exist_ok=True)
    t0 = time.time()
    {"shards": case_shards, "kill": case_kill, "errors": case_errors, "failures": case_failures, "slurm": case_slurm,
     "compare": case_compare, "golden": case_golden, "record-golden": lambda: case_golden(True)}[CASE]()
    print("%s: %d failures, %.1f s" % (CASE, len(FAILURES), time.time() - t0))
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
