#!/usr/bin/python3
"""Bytes written per row of series.csv: a tiny bed run with a row every step, for
100 to 100000 rows, and what the run wrote (wchar of /proc/self/io, which counts a
child's writes once it is reaped) over the rows. series.csv and species.csv are
appended to, so the figure stays the same at every length; a file rewritten whole
at every row would make it grow with the rows.

usage: bench/series_bytes.py [build/tribodem] [ROWS ...]"""
import os
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
exe = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "build", "tribodem")
counts = [int(a) for a in sys.argv[2:]] or [100, 1000, 10000, 100000]
scenario = os.path.join(here, "..", "examples", "pa_pc_vibrated_bed", "scenario.toml")


def wchar():
    with open("/proc/self/io") as f:
        return int(next(line for line in f if line.startswith("wchar:")).split()[1])


print("rows,bytes_written,bytes_per_row,series_csv_bytes")
with tempfile.TemporaryDirectory() as tmp:
    for rows in counts:
        out = os.path.join(tmp, str(rows))
        before = wchar()
        subprocess.run([exe, "run", scenario, "--out", out, "--quiet", "--threads", "1",
                        "--set", 'species.0.mass="0.05 g"', "--set", 'species.1.mass="0.05 g"',
                        "--set", "placement.settle=0.0", "--set", "simulation.dt=1e-6",
                        "--set", f"simulation.duration={rows * 1e-6}", "--set", "output.series_every=1e-6",
                        "--set", "output.snapshot_every=0.0", "--set", "output.particles_csv_every=0.0",
                        "--set", "output.checkpoint_every=0.0"], check=True)
        written = wchar() - before
        size = os.path.getsize(os.path.join(out, "series.csv"))
        print(f"{rows},{written},{written / rows:.0f},{size}", flush=True)
