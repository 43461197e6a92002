"""What the 3D punch-through studies' analyses share (validation/lab3d and
validation/fullscale3d): reading the records rubble writes, the sweep's
table of runs, and means with their spread over repetitions."""
import csv
import math
import os
import statistics


def read_csv(path):
    """The header and rows of a CSV file, its '#' comment lines skipped."""
    with open(path) as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    return rows[0], rows[1:]


def columns(path):
    """A CSV file's columns by name, as floats (nan where not a number)."""
    head, rows = read_csv(path)
    out = {h: [] for h in head}
    for r in rows:
        for h, v in zip(head, r):
            try:
                out[h].append(float(v))
            except ValueError:
                out[h].append(float("nan"))
    return out


def sweep_runs(sweep_dir, status="complete"):
    """The sweep table's rows (dicts of its columns) of the runs with this
    status, each with 'path' set to the run's directory."""
    head, rows = read_csv(os.path.join(sweep_dir, "sweep.csv"))
    out = []
    for r in rows:
        d = dict(zip(head, r))
        if d.get("status") == status:
            d["path"] = os.path.join(sweep_dir, d["run"])
            out.append(d)
    return out


def all_ended(sweep_dir):
    """True when every run of the sweep is complete or failed."""
    path = os.path.join(sweep_dir, "sweep.csv")
    if not os.path.exists(path):
        return False
    head, rows = read_csv(path)
    i = head.index("status")
    return bool(rows) and all(r[i] in ("complete", "failed") for r in rows)


def mean_std(values):
    """Mean, standard deviation and count of the finite values."""
    v = [x for x in values if x is not None and math.isfinite(x)]
    if not v:
        return float("nan"), float("nan"), 0
    return statistics.fmean(v), (statistics.stdev(v) if len(v) > 1 else 0.0), len(v)


def first_reach(xs, ys, level):
    """The x at which the record y(x) first reaches level, or None."""
    for x, y in zip(xs, ys):
        if y == y and y >= level:
            return x
    return None


def fmt(m, s, n, scale=1.0, digits=3, unit=""):
    """'mean +- spread [unit] (n = N)', or '-' without values."""
    if n == 0:
        return "-"
    return "%.*g +- %.*g%s (n = %d)" % (digits, m * scale, 2, s * scale,
                                         " " + unit if unit else "", n)


def save_plot(fig, ax, xlabel, ylabel, path):
    """Labels, grid and legend of a study's plot, written to path."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
