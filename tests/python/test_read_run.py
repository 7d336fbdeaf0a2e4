"""read_run: the run folder's CSV files as pandas DataFrames, the same as plain pandas.read_csv."""
import os

import pandas as pd
import pytest

import tribodem
from conftest import PAPC, SMALL


def test_read_run_gives_the_tables(tmp_path):
    out = str(tmp_path / "run")
    tribodem.Run(tribodem.load_scenario(PAPC, SMALL), out, threads=1).finish()
    data = tribodem.read_run(out)
    for name in ("series", "species", "collisions"):
        table = getattr(data, name)
        assert isinstance(table, pd.DataFrame) and len(table) > 0, name
        assert table.equals(pd.read_csv(os.path.join(out, f"{name}.csv"))), name
    assert data.bins is None and data.departures is None  # no outlets
    assert data.run["status"] == "completed"
    assert len(data.series) == 11  # every 0.2 ms over 2 ms, and t = 0
    assert len(data.particles()) == data.run["particles"]
    assert "PA" in repr(data) or "series" in repr(data)


def test_read_run_of_no_folder(tmp_path):
    with pytest.raises(FileNotFoundError):
        tribodem.read_run(str(tmp_path / "none"))


SEPARATOR = """[simulation]
duration = 0.5
seed = 4
expected_speed = 3.5
[[material]]
name = "PA"
density = 1140
youngs_modulus = 2.7e9
mechanical_youngs_modulus = 5e7
poisson_ratio = 0.39
[[material]]
name = "PC"
density = 1200
youngs_modulus = 2.4e9
mechanical_youngs_modulus = 5e7
poisson_ratio = 0.37
[container]
size = [0.2, 0.03, 0.6]
origin = [-0.1, -0.015, 0.0]
periodic = ["y"]
material = "PA"
electrical = "insulating"
[[field.electrode]]
face = "x-"
potential = "10 kV"
[[field.electrode]]
face = "x+"
potential = "-10 kV"
[air]
drag = true
[[species]]
name = "PA"
material = "PA"
radius = "1.5 mm"
[[species]]
name = "PC"
material = "PC"
radius = { distribution = "uniform", min = "1.2 mm", max = "1.6 mm" }
[[feeder]]
species = "PA"
rate = "800 Hz"
count = 120
charge_to_mass = "5 nC/g"
charge_to_mass_spread = "3 nC/g"
inlet_lo = [-0.01, -0.015, 0.5]
inlet_hi = [0.01, 0.015, 0.55]
velocity = [0.0, 0.0, -0.2]
[[feeder]]
species = "PC"
rate = "800 Hz"
count = 120
charge_to_mass = "-8 nC/g"
charge_to_mass_spread = "3 nC/g"
inlet_lo = [-0.01, -0.015, 0.5]
inlet_hi = [0.01, 0.015, 0.55]
velocity = [0.0, 0.0, -0.2]
[[outlet]]
name = "collector"
below = 0.15
[[bin]]
name = "PC_side"
from = -0.1
to = 0.0
[[bin]]
name = "PA_side"
from = 0.0
to = 0.1
[output]
series_every = 0.01
snapshot_every = 0.1
particles_csv_every = 0.25
"""


def test_read_run_of_a_separator(tmp_path):
    # grains fed between plates and collected in two bins: the tables of a separator, and the
    # particle arrays as grains come and go
    scenario = tmp_path / "separator.toml"
    scenario.write_text(SEPARATOR)
    out = str(tmp_path / "sep")
    run = tribodem.Run(tribodem.load_scenario(str(scenario), {"simulation.duration": 0.4}), out, threads=1)
    run.advance(time=0.1)
    assert run.particles == len(run.positions) == len(run.charges) > 0  # fed so far, none collected yet
    run.finish()
    data = tribodem.read_run(out)
    for name in ("departures", "bins", "splitter"):
        table = getattr(data, name)
        assert isinstance(table, pd.DataFrame) and len(table) > 0, name
        assert table.equals(pd.read_csv(os.path.join(out, f"{name}.csv"))), name
    flow = data.run["flow"]
    assert flow["fed"] == flow["collected"] + flow["in_domain"] + flow["lost"] and flow["collected"] > 0
    assert len(data.departures) == flow["collected"] + flow["lost"]
    # a product's purity from the departures: its species' share of its mass
    side = data.departures[data.departures["bin"] == "PA_side"]
    row = data.bins[(data.bins["bin"] == "PA_side") & (data.bins["species"] == "PA")].iloc[0]
    pa = side[side["species"] == "PA"]["mass_kg"].sum()
    assert row["purity"] == pytest.approx(pa / side["mass_kg"].sum(), rel=1e-8)
