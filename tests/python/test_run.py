"""Runs from Python: the same files as `tribodem run`, advancing by steps, time or to an end,
callbacks, checkpoints and resume, and the GIL released while stepping."""
import hashlib
import json
import os
import signal
import subprocess
import threading
import time

import pytest

import tribodem
from conftest import PAPC, SMALL

# run.json's wall-clock figures and host, as scripts/output_hashes.py leaves them out
TIMING = {"wall_time_s", "settle_wall_time_s", "ns_per_particle_step", "time_split_s", "machine", "threads",
          "scenario_file"}


def digests(folder):
    out = {}
    for root, _, names in os.walk(folder):
        for n in names:
            if n == ".lock":
                continue
            p = os.path.join(root, n)
            if n == "run.json":
                meta = json.loads(open(p).read().replace(folder, "OUT"))
                for k in TIMING:
                    meta.pop(k, None)
                out[os.path.relpath(p, folder)] = json.dumps(meta, sort_keys=True)
            else:
                out[os.path.relpath(p, folder)] = hashlib.sha256(open(p, "rb").read()).hexdigest()
    return out


@pytest.fixture(scope="module")
def cli_run(exe, tmp_path_factory):
    out = str(tmp_path_factory.mktemp("cli") / "run")
    args = [exe, "run", PAPC, "--out", out, "--quiet", "--threads", "2"]
    for k, v in SMALL.items():
        args += ["--set", f"{k}={tribodem.toml_value(v)}"]
    subprocess.run(args, check=True)
    return digests(out)


def test_module_writes_the_cli_files_bit_for_bit(cli_run, tmp_path):
    out = str(tmp_path / "run")
    run = tribodem.Run(tribodem.load_scenario(PAPC, SMALL), out, threads=2)
    assert run.settle()
    seen = []
    assert run.advance(500, callback=lambda r: seen.append(r.step), every=200)
    assert seen == [200, 400, 500] and run.step == 500
    assert run.advance(time=0.0005)
    assert run.finish() == 0 and run.over and run.exit_code == 0
    mine = digests(out)
    assert sorted(mine) == sorted(cli_run)
    assert [k for k in mine if mine[k] != cli_run[k]] == []


def test_checkpoint_and_resume_give_the_same_files(cli_run, tmp_path):
    out = str(tmp_path / "run")
    run = tribodem.Run(tribodem.load_scenario(PAPC, SMALL), out, threads=2)
    run.advance(until=0.001)
    run.checkpoint()
    step = run.step
    del run  # as a crash would leave it: run.json says "running", the checkpoint is there
    again = tribodem.Run.resume(out, threads=1)
    assert again.step == step and str(again.folder) == out
    assert again.finish() == 0
    mine = digests(out)
    run_json = json.loads(mine.pop("run.json")), json.loads(cli_run["run.json"])
    assert {k: v for k, v in mine.items()} == {k: v for k, v in cli_run.items() if k != "run.json"}
    assert run_json[0]["status"] == "completed" and run_json[0]["resolved_scenario"] == run_json[1]["resolved_scenario"]


def test_advance_ends_at_the_end_and_a_callback_can_stop_it(tmp_path):
    run = tribodem.Run(tribodem.load_scenario(PAPC, SMALL), str(tmp_path / "run"), threads=1)
    assert run.advance(10, callback=lambda r: r.step < 6, every=3)  # False after step 6
    assert run.step == 6
    assert not run.advance()  # to the end
    assert run.step == run.total_steps and run.time == pytest.approx(0.002, abs=run.dt)
    assert not run.advance(5) and run.step == run.total_steps
    with pytest.raises(tribodem.Error, match="one of steps, time and until"):
        run.advance(5, time=0.1)
    assert run.finish() == 0


def test_a_callback_error_reaches_python(tmp_path):
    run = tribodem.Run(tribodem.load_scenario(PAPC, SMALL), str(tmp_path / "run"), threads=1)

    def fails(r):
        raise ValueError("from the callback")
    with pytest.raises(ValueError, match="from the callback"):
        run.advance(4, callback=fails, every=2)
    assert run.step == 2 and run.advance(2) and run.step == 4


def test_the_gil_is_released_while_stepping(tmp_path):
    run = tribodem.Run(tribodem.load_scenario(PAPC, SMALL), str(tmp_path / "run"), threads=1)
    run.settle()
    worker = threading.Thread(target=run.advance, args=(1500,))
    count = refused = 0
    worker.start()
    while worker.is_alive():
        count += 1
        try:
            run.step
        except RuntimeError:  # one call at a time: not while it steps
            refused += 1
    worker.join()
    assert run.step == 1500
    assert count > 1000 and refused > 0  # the loop ran while the steps did


def test_a_run_folder_in_use_is_refused(tmp_path):
    out = str(tmp_path / "run")
    sc = tribodem.load_scenario(PAPC, SMALL)
    first = tribodem.Run(sc, out)
    with pytest.raises(tribodem.Error):
        tribodem.Run(sc, out, overwrite=True)
    del first
    tribodem.Run(sc, out, overwrite=True).finish()


def test_ctrl_c_stops_with_a_checkpoint_and_keyboard_interrupt(tmp_path):
    out = str(tmp_path / "run")
    long = dict(SMALL, **{"simulation.duration": 1.0})  # some minutes: the signal comes first
    run = tribodem.Run(tribodem.load_scenario(PAPC, long), out, threads=1)
    run.settle()
    threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    with pytest.raises(KeyboardInterrupt):
        run.advance()
    assert run.over and run.exit_code == 128 + signal.SIGINT and 0 < run.step < run.total_steps
    step = run.step
    del run
    assert json.load(open(os.path.join(out, "run.json")))["status"] == "interrupted"
    again = tribodem.Run.resume(out)
    assert again.step == step and not again.over
    del again
    with pytest.raises(KeyboardInterrupt):  # Python's own handler is back
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(1)
