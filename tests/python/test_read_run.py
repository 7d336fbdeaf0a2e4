"""read_run: the run folder's CSV files as pandas DataFrames, the same as plain pandas.read_csv."""
import os

import pandas as pd
import pytest

import tribodem
from conftest import PAPC, ROOT, SMALL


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


def test_read_run_of_a_separator(tmp_path):
    # grains fed between plates and collected in two bins: the tables of a separator, and the
    # particle arrays as grains come and go
    scenario = os.path.join(ROOT, "tests", "reference", "small_separator.toml")
    out = str(tmp_path / "sep")
    run = tribodem.Run(tribodem.load_scenario(scenario, {"simulation.duration": 0.4}), out, threads=1)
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
