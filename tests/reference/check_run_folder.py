#!/usr/bin/python3
"""The run folder, settling, and the messages of run and resume:
- settling ends at rest (kinetic-energy criterion) or at its maximum time, and says which,
  on stderr and in run.json;
- a signal while settling ends the run with exit code 128 + signal, a message and run.json
  "interrupted"; resume then says to start again with --overwrite;
- a second process in a locked run folder is refused, naming the holder's pid (exit 2);
- a new run into a non-empty folder is refused; --overwrite clears tribodem's files only;
- resume: a completed run, a checkpoint that is a folder, one of another run, an edited
  scenario.resolved.toml each get a clear message, exit code 2;
- command-line errors exit 2, --help 0; a run of no particles ends with a sane line."""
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
         "--set", "container.size=[0.02, 0.02, 0.04]", "--set", "simulation.duration=0.002",
         "--set", "output.series_every=0.0002", "--set", "output.snapshot_every=0.001",
         "--set", "output.particles_csv_every=0.001"]


def run(args, **kw):
    return subprocess.run([exe] + args, capture_output=True, text=True, **kw)


def status(d):
    return json.load(open(os.path.join(d, "run.json")))


def wait_for(path, p, seconds=60):
    deadline = time.time() + seconds
    while not os.path.exists(path) and time.time() < deadline and p.poll() is None:
        time.sleep(0.01)


with tempfile.TemporaryDirectory() as tmp:
    # while a run settles, its folder is locked; a signal then ends it with a word
    sig = os.path.join(tmp, "signalled")
    p = subprocess.Popen([exe, "run", scenario, "--out", sig, "--quiet", "--threads", "1", "--set", "placement.settle=20.0"]
                         + small, stderr=subprocess.PIPE, text=True)
    wait_for(os.path.join(sig, "run.json"), p)
    time.sleep(0.3)
    second = run(["run", scenario, "--out", sig, "--quiet", "--overwrite"] + small)
    check(second.returncode == 2 and f"pid {p.pid}" in second.stderr,
          f"a second run into a folder in use is refused: {second.stderr.strip()[:150]}")
    second = run(["resume", sig, "--quiet"])
    check(second.returncode == 2 and f"pid {p.pid}" in second.stderr,
          f"a resume of a folder in use is refused: {second.stderr.strip()[:150]}")
    p.send_signal(signal.SIGINT)
    err = p.communicate(timeout=60)[1]
    js = status(sig)
    check(p.returncode == 128 + signal.SIGINT and "while settling" in err and js["status"] == "interrupted"
          and "--overwrite" in js["message"],
          f"SIGINT while settling: exit {p.returncode}, run.json {js['status']}: {js['message'][:120]}")
    r = run(["resume", sig, "--quiet"])
    check(r.returncode == 2 and "no checkpoint" in r.stderr and "--overwrite" in r.stderr,
          f"resume after an interrupted settling: {r.stderr.strip()[:160]}")

    # settling: at rest before its maximum time, or stopped at it
    rest = os.path.join(tmp, "rest")
    r = run(["run", scenario, "--out", rest, "--threads", "2", "--set", "placement.settle=1.0"] + small)
    st = status(rest).get("settling", {}) if r.returncode == 0 else {}
    check(r.returncode == 0 and "settled       at rest after" in r.stderr and st.get("ended") == "at rest"
          and st["time_s"] < 1.0 and st["kinetic_energy_per_mgd"] < st["rest_energy_per_mgd"] == 1e-5,
          f"a small bed settles to rest: {[l for l in r.stderr.splitlines() if 'settl' in l]}, run.json {st}")
    short = os.path.join(tmp, "short")
    r = run(["run", scenario, "--out", short, "--set", "placement.settle=0.003"] + small)
    st = status(short).get("settling", {}) if r.returncode == 0 else {}
    check(r.returncode == 0 and "stopped at the maximum 0.003 s, still moving" in r.stderr
          and st.get("ended") == "maximum time" and st["kinetic_energy_per_mgd"] > 1e-5,
          f"settling past its maximum time says so: {[l for l in r.stderr.splitlines() if 'settl' in l]}")

    # a completed run is not resumed; a non-empty folder is refused, or cleared of tribodem's files only
    used = os.path.join(tmp, "used")
    r = run(["run", scenario, "--out", used, "--quiet", "--set", "placement.settle=0.003"] + small)
    r = run(["resume", used, "--quiet"])
    check(r.returncode == 2 and "is completed (run.json status completed); nothing to resume" in r.stderr,
          f"resume of a completed run: {r.stderr.strip()[:140]}")
    r = run(["run", scenario, "--out", used, "--quiet"] + small)
    check(r.returncode == 2 and "not empty" in r.stderr and "--overwrite" in r.stderr,
          f"a new run into a used folder is refused: {r.stderr.strip()[:120]}")
    open(os.path.join(used, "notes.txt"), "w").write("mine\n")
    open(os.path.join(used, "particles", "mine.csv"), "w").write("mine\n")
    os.makedirs(os.path.join(used, "analysis"))
    r = run(["run", scenario, "--out", used, "--quiet", "--overwrite", "--set", "simulation.duration=0.0005",
             "--set", "output.particles_csv_every=0.0005", "--set", "placement.settle=0.0"] + small[:6])
    left = sorted(os.listdir(os.path.join(used, "particles")))
    check(r.returncode == 0 and os.path.exists(os.path.join(used, "notes.txt")) and left == ["000000.csv", "000001.csv", "mine.csv"]
          and os.path.isdir(os.path.join(used, "analysis")) and status(used)["steps"] < 1000,
          f"--overwrite keeps the user's files, removes the old run's: particles/ holds {left} {r.stderr.strip()[:200]}")

    # resume: clear messages
    a, b = os.path.join(tmp, "a"), os.path.join(tmp, "b")
    quick = small + ["--set", "placement.settle=0.003"]
    check(run(["run", scenario, "--out", a, "--quiet", "--checkpoint-at-step", "100"] + quick).returncode == 0 and
          run(["run", scenario, "--out", b, "--quiet", "--checkpoint-at-step", "100", "--set", "contact.restitution=0.5"]
              + quick).returncode == 0, "two runs stopped at a checkpoint")
    shutil.copy(os.path.join(b, "checkpoint.bin"), os.path.join(a, "checkpoint.bin"))
    r = run(["resume", a, "--quiet"])
    check(r.returncode == 2 and "belongs to another run" in r.stderr, f"a checkpoint of another run: {r.stderr.strip()[:140]}")
    toml = open(os.path.join(b, "scenario.resolved.toml")).read()
    open(os.path.join(b, "scenario.resolved.toml"), "w").write(toml.replace("restitution = 0.5", "restitution = 0.6"))
    r = run(["resume", b, "--quiet"])
    check(r.returncode == 2 and "was edited" in r.stderr, f"an edited scenario.resolved.toml: {r.stderr.strip()[:140]}")
    os.remove(os.path.join(b, "checkpoint.bin"))
    os.remove(os.path.join(b, "checkpoint.bin.prev"))
    os.makedirs(os.path.join(b, "checkpoint.bin"))
    r = run(["resume", b, "--quiet"])
    check(r.returncode == 2 and "is a folder" in r.stderr, f"a checkpoint that is a folder: {r.stderr.strip()[:140]}")

    # the command line
    for args, code in ((["run", scenario, "--out", os.path.join(tmp, "x"), "--no-such-flag"], 2), (["run"], 2),
                       ([], 2), (["resume", a, "--checkpoint-at-step", "-5"], 2),
                       (["run", scenario, "--out", os.path.join(tmp, "x"), "--checkpoint-at-step", "-1"], 2),
                       (["--help"], 0), (["run", "--help"], 0), (["--version"], 0)):
        r = run(args)
        check(r.returncode == code, f"tribodem {' '.join(args[-2:])}: exit {r.returncode} (wants {code})")
    none = os.path.join(tmp, "none")
    r = run(["run", scenario, "--out", none] + small + ["--set", 'species.0.mass="0 g"', "--set", 'species.1.mass="0 g"',
                                                        "--set", "placement.settle=0.0"])
    done = [l for l in r.stderr.splitlines() if l.startswith("done")]
    check(r.returncode == 0 and done and "inf" not in done[0] and "no particles" in done[0], f"no particles: {done}")

check.finish()
