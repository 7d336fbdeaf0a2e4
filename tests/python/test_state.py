"""The particles as numpy arrays: dtypes, shapes, read-only views kept alive by their base,
and the charges and velocities set between steps."""
import gc

import numpy as np
import pytest

import tribodem
from conftest import PAPC, SMALL


@pytest.fixture
def run(tmp_path):
    r = tribodem.Run(tribodem.load_scenario(PAPC, SMALL), str(tmp_path / "run"), threads=1)
    r.settle()
    return r


def test_arrays_have_their_dtypes_and_shapes(run):
    n = run.particles
    assert n > 100
    want = {"positions": (np.float64, (n, 3)), "velocities": (np.float64, (n, 3)),
            "angular_velocities": (np.float64, (n, 3)), "radii": (np.float64, (n,)),
            "masses": (np.float64, (n,)), "charges": (np.float64, (n,)), "species": (np.int32, (n,)),
            "ids": (np.int64, (n,))}
    for name, (dtype, shape) in want.items():
        a = getattr(run, name)
        assert a.dtype == dtype and a.shape == shape, name
        assert not a.flags.writeable, name
    assert sorted(run.ids) == list(range(n))
    assert set(run.species) == {0, 1}
    assert np.allclose(run.radii, 1.5e-3)
    assert (run.positions[:, 2] > 0).all()


def test_arrays_are_views_that_keep_the_run_alive(tmp_path):
    r = tribodem.Run(tribodem.load_scenario(PAPC, SMALL), str(tmp_path / "run"), threads=1)
    x = r.positions
    assert x.base is not None and not x.flags.owndata
    first = x.copy()
    del r
    gc.collect()
    assert np.array_equal(x, first)  # the run lives on in the array's base
    with pytest.raises(ValueError):
        x[0, 0] = 1.0


def test_set_charges_and_velocities_between_steps(run):
    n = run.particles
    q = np.where(run.species == 0, 1e-12, -1e-12)
    run.set_charges(q)
    assert np.array_equal(run.charges, q)
    v = np.zeros((n, 3))
    v[:, 2] = 0.1
    run.set_velocities(v)
    assert np.array_equal(run.velocities, v)
    z = run.positions[:, 2].copy()
    run.advance(20)  # the charge accounts took the new charges: conservation holds at the outputs
    assert (run.positions[:, 2] - z).mean() > 0
    assert run.finish() == 0


def test_setters_check_what_they_are_given(run):
    with pytest.raises(tribodem.Error, match="shape"):
        run.set_charges(np.zeros(3))
    with pytest.raises(tribodem.Error, match="shape"):
        run.set_velocities(np.zeros(run.particles))
    q = np.zeros(run.particles)
    q[5] = np.nan
    with pytest.raises(tribodem.Error, match="not finite"):
        run.set_charges(q)
    assert np.all(run.charges == 0)  # nothing was set
