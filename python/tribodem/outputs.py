"""The files of a run folder as pandas DataFrames (every CSV there opens with plain
pandas.read_csv: one header line, no comments)."""
import glob
import json
import os

import pandas as pd


class RunData:
    """What read_run gives: each table a DataFrame, or None when the run has not written it.

    series      series.csv: time, energies, heights, contacts, charges, one row per output time
    species     species.csv: per species and output time (q, q/m, ...)
    collisions  collisions.csv: collisions by pair type (species-species, species-wall)
    departures  departures.csv: every grain that left by an outlet or was lost (feeders, outlets)
    bins        bins.csv: each product's grains, purity and recovery by species (with outlets)
    splitter    splitter.csv: purity and recovery against a splitter's position (with bins)
    run         run.json as a dict (status, steps, the resolved scenario, ...)
    particles_files, histogram_files: the paths of particles/*.csv and histograms/*.csv, in order
    """

    def __init__(self, folder):
        self.folder = os.fspath(folder)
        self.series = self._csv("series.csv")
        self.species = self._csv("species.csv")
        self.collisions = self._csv("collisions.csv")
        self.departures = self._csv("departures.csv")
        self.bins = self._csv("bins.csv")
        self.splitter = self._csv("splitter.csv")
        path = os.path.join(self.folder, "run.json")
        self.run = json.load(open(path)) if os.path.exists(path) else None
        self.particles_files = sorted(glob.glob(os.path.join(self.folder, "particles", "*.csv")))
        self.histogram_files = sorted(glob.glob(os.path.join(self.folder, "histograms", "*.csv")))

    def _csv(self, name):
        path = os.path.join(self.folder, name)
        return pd.read_csv(path) if os.path.exists(path) else None

    def particles(self, index=-1):
        """particles/NNNNNN.csv as a DataFrame: the last one by default."""
        return pd.read_csv(self.particles_files[index])

    def __repr__(self):
        have = [k for k in ("series", "species", "collisions", "departures", "bins", "splitter") if getattr(self, k) is not None]
        return f"<tribodem.RunData {self.folder}: {', '.join(have)}, {len(self.particles_files)} particles files>"


def read_run(folder):
    """The series, species, collisions (and with outlets departures, bins and splitter) of a run folder as DataFrames."""
    if not os.path.isdir(folder):
        raise FileNotFoundError(f"no run folder '{folder}'")
    return RunData(folder)
