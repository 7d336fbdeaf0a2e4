#!/usr/bin/python3
"""Checkpoints and restarts, with charging and the mesh field on:
- a run stopped half way with a checkpoint and resumed (on another thread count)
  writes the same files, byte for byte, as the run done in one go, also in a tall
  periodic box where the mesh's grid follows the highest grain;
- so does a run done in three pieces, resumed once with a stop of its own (what
  bench/compare_peers.sh's SEGMENTS does), whose run.json counts each piece's steps;
- so does a real process stopped by SIGTERM at an arbitrary step;
- so does a run whose checkpoint.bin is damaged or missing, from checkpoint.bin.prev,
  cutting series.csv and species.csv back to that checkpoint's length;
- a damaged, truncated or foreign checkpoint is refused with a message, exit code 2."""
import filecmp
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import Checks  # noqa: E402

exe, scenario = sys.argv[1], sys.argv[2]
check = Checks()


small = ["--set", 'species.0.mass="1.5 g"', "--set", 'species.1.mass="1.5 g"',
         "--set", "container.size=[0.02, 0.02, 0.04]", "--set", "simulation.duration=0.004",
         "--set", "placement.settle=0.002", "--set", "charging.speedup=100.0", "--set", 'field.solver="mesh"',
         "--set", "field.update_interval=10", "--set", "output.series_every=0.0002",
         "--set", "output.snapshot_every=0.001", "--set", "output.particles_csv_every=0.001"]


def files(d):
    out = []
    for root, _, names in os.walk(d):
        for n in names:
            rel = os.path.relpath(os.path.join(root, n), d)
            if rel != "run.json":
                out.append(rel)
    return sorted(out)


def same(a, b, what):
    fa, fb = files(a), files(b)
    diff = [f for f in fa if f not in fb or not filecmp.cmp(os.path.join(a, f), os.path.join(b, f), shallow=False)]
    check(fa == fb and not diff, f"{what}: {len(fa)} files identical" + (f" (differ: {diff[:3]}, missing: {set(fa) ^ set(fb)})" if diff or fa != fb else ""))


with tempfile.TemporaryDirectory() as tmp:
    whole, halves, killed = (os.path.join(tmp, n) for n in ("whole", "halves", "killed"))
    subprocess.run([exe, "run", scenario, "--out", whole, "--quiet", "--threads", "2"] + small, check=True)

    r = subprocess.run([exe, "run", scenario, "--out", halves, "--quiet", "--threads", "2", "--checkpoint-at-step", "2700"] + small)
    check(r.returncode == 0 and os.path.exists(os.path.join(halves, "checkpoint.bin")), "stopped at step 2700 with a checkpoint")
    good = os.path.join(tmp, "good.bin")
    shutil.copy(os.path.join(halves, "checkpoint.bin"), good)
    subprocess.run([exe, "resume", halves, "--quiet", "--threads", "1"], check=True)
    same(whole, halves, "run + checkpoint + resume on 1 thread")
    check(not os.path.exists(os.path.join(halves, "checkpoint.bin")), "a finished run removes its checkpoint")

    thirds = os.path.join(tmp, "thirds")
    r = subprocess.run([exe, "run", scenario, "--out", thirds, "--quiet", "--threads", "2", "--checkpoint-at-step", "1500"] + small)
    check(r.returncode == 0, "three pieces: stopped at step 1500")
    r = subprocess.run([exe, "resume", thirds, "--quiet", "--checkpoint-at-step", "1500"], capture_output=True, text=True)
    check(r.returncode == 2 and "at step 1500 already" in r.stderr, f"a stop not past the checkpoint is refused: {r.stderr.strip()[:100]}")
    r = subprocess.run([exe, "resume", thirds, "--quiet", "--threads", "1", "--checkpoint-at-step", "2700"])
    piece = json.load(open(os.path.join(thirds, "run.json")))
    check(r.returncode == 0 and os.path.exists(os.path.join(thirds, "checkpoint.bin")) and piece["steps"] == 1200,
          f"three pieces: resumed and stopped again at step 2700, run.json counts {piece['steps']} steps (wants 1200)")
    subprocess.run([exe, "resume", thirds, "--quiet", "--threads", "2"], check=True)
    same(whole, thirds, "run + resume with a stop + resume")

    # checkpoint.bin damaged or missing: resume goes on from checkpoint.bin.prev, saying so, and cuts
    # series.csv and species.csv back to that checkpoint's rows (the rows after it are written again)
    for damage in ("flipped", "missing"):
        d = os.path.join(tmp, "prev_" + damage)
        r = subprocess.run([exe, "run", scenario, "--out", d, "--quiet", "--threads", "2", "--checkpoint-at-step", "1500"] + small)
        r2 = subprocess.run([exe, "resume", d, "--quiet", "--checkpoint-at-step", "2700"])
        rows = open(os.path.join(d, "series.csv")).read().count("\n")
        ck = os.path.join(d, "checkpoint.bin")
        if damage == "missing":
            os.remove(ck)
        else:
            data = bytearray(open(ck, "rb").read())
            data[-50] ^= 0x55
            open(ck, "wb").write(bytes(data))
        r3 = subprocess.run([exe, "resume", d, "--quiet", "--checkpoint-at-step", "2000"], capture_output=True, text=True)
        # the good one took the damaged one's place, so the checkpoint at 2000 kept it as .prev
        os.remove(ck)
        r4 = subprocess.run([exe, "resume", d, "--quiet"], capture_output=True, text=True)
        check(r.returncode == 0 and r2.returncode == 0 and r3.returncode == 0 and "checkpoint.bin.prev" in r3.stderr
              and r4.returncode == 0 and "checkpoint.bin.prev" in r4.stderr,
              f"checkpoint.bin {damage}: resumed from checkpoint.bin.prev, said on stderr: {r3.stderr.strip()[:160]}")
        same(whole, d, f"checkpoint.bin {damage}, series.csv {rows} lines long, resumed from the one before")

    # rows appended after the checkpoint (as by a run killed outright) are cut off on resume
    cut = os.path.join(tmp, "cut")
    r = subprocess.run([exe, "run", scenario, "--out", cut, "--quiet", "--threads", "2", "--checkpoint-at-step", "2700"] + small)
    for name in ("series.csv", "species.csv"):
        with open(os.path.join(cut, name), "a") as f:
            f.write("0.99,written after the checkpoint\n" * 3)
    subprocess.run([exe, "resume", cut, "--quiet"], check=True)
    same(whole, cut, "rows after the checkpoint cut off on resume")
    shutil.rmtree(cut)
    r = subprocess.run([exe, "run", scenario, "--out", cut, "--quiet", "--threads", "2", "--checkpoint-at-step", "2700"] + small)
    with open(os.path.join(cut, "series.csv"), "r+") as f:
        f.truncate(100)
    r = subprocess.run([exe, "resume", cut, "--quiet"], capture_output=True, text=True)
    check(r.returncode == 2 and "fewer than" in r.stderr, f"a series.csv shorter than the checkpoint's is refused: {r.stderr.strip()[:120]}")

    p = subprocess.Popen([exe, "run", scenario, "--out", killed, "--quiet", "--threads", "2"] + small)
    marker = os.path.join(killed, "particles", "000001.csv")
    deadline = time.time() + 120
    while not os.path.exists(marker) and time.time() < deadline and p.poll() is None:
        time.sleep(0.01)
    p.send_signal(signal.SIGTERM)
    rc = p.wait()
    check(rc == 128 + signal.SIGTERM, f"SIGTERM: exit code {rc} (wants {128 + signal.SIGTERM})")
    check(os.path.exists(os.path.join(killed, "checkpoint.bin")), "SIGTERM: a checkpoint is written")
    subprocess.run([exe, "resume", killed, "--quiet"], check=True)
    same(whole, killed, "SIGTERM mid-run + resume")

    # periodic in x and y over a grounded floor, in a tall box: the mesh's grid follows the highest
    # grain (and refreshes the short-range part alone in between); a resumed run picks the same grids
    tall = small + ["--set", "container.size=[0.03, 0.03, 0.08]", "--set", 'container.periodic=["x", "y"]',
                    "--set", "field.short_range_interval=3"]
    t_whole, t_halves = os.path.join(tmp, "tall_whole"), os.path.join(tmp, "tall_halves")
    subprocess.run([exe, "run", scenario, "--out", t_whole, "--quiet", "--threads", "2"] + tall, check=True)
    r = subprocess.run([exe, "run", scenario, "--out", t_halves, "--quiet", "--threads", "2", "--checkpoint-at-step", "2700"] + tall)
    check(r.returncode == 0, "tall periodic box: stopped at step 2700")
    subprocess.run([exe, "resume", t_halves, "--quiet", "--threads", "1"], check=True)
    same(t_whole, t_halves, "tall periodic box (the mesh's grid following the grains): run + checkpoint + resume")

    # damaged checkpoints are refused
    data = open(good, "rb").read()
    cases = {"a flipped byte": data[:-100] + bytes([data[-100] ^ 0x55]) + data[-99:],
             "a truncated file": data[: len(data) // 2], "another file": b"not a checkpoint at all",
             "an empty file": b""}
    for what, content in cases.items():
        d = os.path.join(tmp, "bad")
        shutil.rmtree(d, ignore_errors=True)
        shutil.copytree(halves, d)
        open(os.path.join(d, "checkpoint.bin"), "wb").write(content)
        r = subprocess.run([exe, "resume", d, "--quiet"], capture_output=True, text=True)
        check(r.returncode == 2 and "checkpoint" in r.stderr, f"{what} is refused: {r.stderr.strip()[:110]}")

    # a run folder that cannot be written: a clear message, exit code 2, nothing half-written
    blocker = os.path.join(tmp, "a_file")
    open(blocker, "w").write("x")
    r = subprocess.run([exe, "run", scenario, "--out", os.path.join(blocker, "run"), "--quiet"] + small, capture_output=True, text=True)
    check(r.returncode == 2 and "cannot create the run folder" in r.stderr, f"unwritable run folder: {r.stderr.strip()[:90]}")
    d = os.path.join(tmp, "blocked")
    os.makedirs(d)
    open(os.path.join(d, "snapshots"), "w").write("x")
    r = subprocess.run([exe, "run", scenario, "--out", d, "--quiet", "--overwrite"] + small, capture_output=True, text=True)
    check(r.returncode == 2 and "cannot create" in r.stderr and '"failed"' in open(os.path.join(d, "run.json")).read(),
          f"unwritable output: {r.stderr.strip()[:90]}; run.json says failed")

check.finish()
