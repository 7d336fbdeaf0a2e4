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
    assert data.bins is None  # no separator yet
    assert data.run["status"] == "completed"
    assert len(data.series) == 11  # every 0.2 ms over 2 ms, and t = 0
    assert len(data.particles()) == data.run["particles"]
    assert "PA" in repr(data) or "series" in repr(data)


def test_read_run_of_no_folder(tmp_path):
    with pytest.raises(FileNotFoundError):
        tribodem.read_run(str(tmp_path / "none"))
