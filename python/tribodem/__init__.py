"""tribodem from Python: scenarios, runs and their particles, and the files of a run folder.

    import tribodem
    sc = tribodem.load_scenario("examples/vibrated_bed/scenario.toml", {"simulation.duration": 0.01})
    run = tribodem.Run(sc, "runs/bed", overwrite=True, threads=2)
    run.settle()
    while run.advance(1000):
        print(run.time, run.charges.sum())
    run.finish()
    data = tribodem.read_run("runs/bed")     # pandas DataFrames: data.series, data.species, ...

The runs are the command line's own (`tribodem run`): the same code, the same files.
docs/python.md has the whole interface.
"""
import os
import tomllib

from ._tribodem import Error, Run, Scenario, __version__, check  # noqa: F401
from . import _tribodem
from .outputs import RunData, read_run  # noqa: F401

__all__ = ["Error", "Run", "RunData", "Scenario", "check", "load_scenario", "read_run", "toml_value"]


Scenario.resolved = property(lambda self: tomllib.loads(self.resolved_toml),
                              doc="Every key as a dict (SI units, defaults filled), as scenario.resolved.toml has it.")


def toml_value(value):
    """A Python value as the TOML text of a --set override: "3 mm" -> '"3 mm"', [1, 2] -> '[1, 2]'."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + "}"
    return repr(value)  # int, float (nan and inf are TOML's too)


def _overrides(overrides):
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [f"{k}={toml_value(v)}" for k, v in overrides.items()]
    if isinstance(overrides, str):
        return [overrides]
    return [str(o) for o in overrides]


def load_scenario(source, overrides=None, name="<dict>"):
    """A validated Scenario from a TOML file (a path) or a dict of the same tables.

    overrides: the command line's --set, as "key=value" strings (values in TOML, as with
    --set) or a dict {key: value} (Python values: "3 mm", 0.5, [0.02, 0.02, 0.04]).
    name: what a dict's errors name as their file. Raises tribodem.Error, with e.file,
    e.line, e.column and e.key, for whatever `tribodem check` would refuse.
    """
    sets = _overrides(overrides)
    if isinstance(source, dict):
        return _tribodem._load_dict(source, sets, name)
    return _tribodem._load_file(os.fspath(source), sets)
