"""Nothing grows over 1000 create/destroy cycles of a scenario and a run (a tiny one)."""
import os
import shutil
import tempfile

import numpy as np

import tribodem
from conftest import BED, TINY


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def cycle(out):
    sc = tribodem.load_scenario(BED, TINY)
    run = tribodem.Run(sc, out, overwrite=True, threads=1)
    run.advance()
    x = run.positions  # a view whose base is the run: both go together
    run.set_charges(np.zeros(run.particles))
    assert x.shape == (8, 3) and run.finish() == 0


def test_no_growth_over_1000_cycles(tmp_path):
    # in memory where there is a tmpfs: a run's files are put on disk (fsync), some 10 ms a run
    shm = "/dev/shm" if os.access("/dev/shm", os.W_OK) else None
    folder = tempfile.mkdtemp(dir=shm) if shm else str(tmp_path)
    out = os.path.join(folder, "run")
    try:
        for _ in range(100):  # the allocator's and the caches' first growth
            cycle(out)
        before = rss_bytes()
        for _ in range(1000):
            cycle(out)
        grown = rss_bytes() - before
    finally:
        if shm:
            shutil.rmtree(folder, ignore_errors=True)
    assert grown < 2 << 20, f"resident memory grew by {grown / 2**20:.2f} MiB over 1000 cycles"
