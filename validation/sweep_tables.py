"""Readers shared by the validation analyses of punch-through sweeps
(validation/punch2d_sweep, mass_scaling, punch_work_precision): numbers
from CSV cells, run histories, and the rows of a sweep's sweep.csv."""
import csv
import os


def num(s):
    """A CSV cell as a float; nan for an empty or non-numeric cell."""
    try:
        return float(s)
    except (TypeError, ValueError):
        return float("nan")


def read_history(path):
    """A run's history.csv as {column name: list of floats}."""
    with open(path) as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    cols = {h: [] for h in rows[0]}
    for r in rows[1:]:
        for h, v in zip(rows[0], r):
            cols[h].append(num(v))
    return cols


def read_sweep(sweep_dir):
    """The rows of SWEEP_DIR/sweep.csv as dicts."""
    with open(os.path.join(sweep_dir, "sweep.csv")) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))
