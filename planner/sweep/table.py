"""The sweep's table: one row per point, written as CSV and Parquet (pandas with
pyarrow), atomically, with typed columns.  A missing value is a null in
Parquet and an empty field in CSV, never a NaN."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from contacts.errors import InputError
from planner.output import write_file_atomically

# Column -> pandas dtype, for every column that is not a varied parameter.
FIXED = {
    "point": "Int64", "seed": "Int64", "status": "string", "message": "string", "path": "string",
    "strategy_found": "boolean", "steps": "Int64", "margin": "Float64", "certified": "boolean",
    "trials": "Int64", "engine": "string",
    "planner_inserted": "Int64", "planner_rate": "Float64",
    "robot_inserted": "Int64", "robot_rate": "Float64",
    "push_inserted": "Int64", "push_rate": "Float64",
    "drake_inserted": "Int64", "drake_rate": "Float64",
    "plan_s": "Float64", "check_s": "Float64", "simulate_s": "Float64",
}
TIMES = ("plan_s", "check_s", "simulate_s")
# columns added after sweeps were first written: a table without them still resumes (null)
LATER = ("engine", "drake_inserted", "drake_rate")
CSV, PARQUET = "table.csv", "table.parquet"


def frame(rows: list[dict], params: list[str]) -> pd.DataFrame:
    """Rows in point order, columns in a fixed order with fixed types."""
    cols = ["point", *params, *[c for c in FIXED if c != "point"]]
    df = pd.DataFrame(sorted(rows, key=lambda r: r["point"]), columns=cols)
    types = {**{p: "Float64" for p in params}, **FIXED}
    return df.astype(types)


def write(folder: Path, rows: list[dict], params: list[str]) -> pd.DataFrame:
    df = frame(rows, params)
    for name, writer in ((CSV, lambda p: df.to_csv(p, index=False, na_rep="")),
                         (PARQUET, lambda p: df.to_parquet(p, index=False, engine="pyarrow"))):
        write_file_atomically(folder / name, writer)
    return df


def read(folder: Path, params: list[str]) -> list[dict]:
    """The rows already done (for ``--resume``); [] when there is no table yet."""
    path = folder / PARQUET
    if not path.is_file():
        return []
    try:
        df = pd.read_parquet(path, engine="pyarrow")
    except Exception as exc:  # a damaged table is the user's to remove, not a traceback
        raise InputError("--resume", str(path), f"cannot be read ({type(exc).__name__})") from None
    missing = [c for c in ["point", *params, *FIXED] if c not in df.columns and c not in LATER]
    if missing:
        raise InputError("--resume", str(path), f"lacks columns {', '.join(missing[:5])}")
    out = []
    for rec in df.to_dict(orient="records"):
        out.append({k: (None if pd.isna(v) else (v.item() if hasattr(v, "item") else v))
                    for k, v in rec.items()})
    return out
