#!/usr/bin/python3
"""Reads an aakd trajectory the way an engineer would, with no aakd code: pandas when installed, otherwise the
csv module reading exactly what pd.read_csv(path, float_precision="round_trip") reads (first line = header,
comma separated, every cell a number). Prints a JSON summary for tests/trajectories/test_trajectory_io.cpp."""
import csv
import json
import pathlib
import sys

path = pathlib.Path(sys.argv[1])
meta = json.loads(path.with_suffix(".meta.json").read_text())
assert meta["format"] == "aakd-trajectory" and meta["version"] == 1, meta.get("version")

try:
    import pandas as pd
except ImportError:
    pd = None

if pd is not None:
    df = pd.read_csv(path, float_precision="round_trip")
    columns = list(df.columns)
    rows = len(df)
    assert all(str(t).startswith(("float", "int")) for t in df.dtypes), df.dtypes
    tau = float(df["tau/right_knee"].iloc[-1])
    phase = df["phase"].map(dict(enumerate(meta["phases"]))).iloc[-1]
    reader = "pandas " + pd.__version__
else:
    with open(path, newline="") as f:
        table = list(csv.reader(f))
    columns, body = table[0], table[1:]
    values = [[float(cell) for cell in row] for row in body]  # every cell numeric, as pandas needs
    assert all(len(row) == len(columns) for row in values)
    rows = len(values)
    tau = values[-1][columns.index("tau/right_knee")]
    phase = meta["phases"][int(values[-1][columns.index("phase")])]
    reader = "csv module (pandas not installed)"

assert rows == meta["samples"], (rows, meta["samples"])
json.dump({"columns": columns, "rows": rows, "robot": meta["robot"]["name"], "tau_right_knee_last": tau,
           "phase_last": phase, "reader": reader}, sys.stdout)
