#!/usr/bin/env python3
"""The archives of docs/generalisation.md's "Where search cannot follow": every
benchmark document (uavrelay benchmark --json) of a folder in one compressed
JSON, per scenario without the per-step lists (the baselines' rows in run 0
only, values to 3 decimals), and the evaluation rows of every run folder in
one compressed CSV. With --keep the archives already at --out keep what the
folders do not replace (a benchmark by its name, a run's rows by its folder's).

    .venv/bin/python bench/studies/settings_archive.py --benchmarks DIR --runs DIR \
        --out docs/results/settings [--keep]
"""
from __future__ import annotations

import argparse
import csv
import glob
import gzip
import json
import os

KEEP = ("gap_db", "min_user_power_dbm", "return", "separation_blocked_steps")


def entry(e):
    out = {k: e[k] for k in KEEP if k in e}
    for part in ("mobility", "noise"):
        if part in e:
            out[part] = {k: v for k, v in e[part].items() if not isinstance(v, list)}
    return out


def rounded(x):
    if isinstance(x, float):
        return round(x, 3)
    if isinstance(x, dict):
        return {k: rounded(v) for k, v in x.items()}
    if isinstance(x, list):
        return [rounded(v) for v in x]
    return x


def scenario(row, first):
    """A scenario's row: the policies' entries; the stored baselines in run 0 only."""
    out = {"index": row["index"], "seed": row["seed"],
           "oracle_min_user_power_dbm": row.get("oracle_min_user_power_dbm")}
    for k, v in row.items():
        if isinstance(v, dict) and ("gap_db" in v or "min_user_power_dbm" in v):
            if first or k in ("policy", "baseline"):
                out[k] = entry(v)
    return out


def suite(b, first):
    return {"name": b["name"], "setting": b.get("setting", "static"), "summary": b["summary"],
            "scenarios": [scenario(r, first) for r in b["scenarios"]]}


def strip(doc):
    runs = doc["runs"] if "runs" in doc else [doc]
    out = {"runs": [{"agent": r["agent"], "baseline": r.get("baseline"),
                     "suites": [suite(b, i == 0) for b in r["suites"]]}
                    for i, r in enumerate(runs)]}
    if "across_runs" in doc:
        out["across_runs"] = doc["across_runs"]
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    p.add_argument("--benchmarks", required=True, help="folder of benchmark JSON documents")
    p.add_argument("--runs", required=True, help="folder of run folders (NAME-sK)")
    p.add_argument("--out", required=True, help="prefix: writes PREFIX-benchmark.json.gz "
                                                "and PREFIX-runs.csv.gz")
    p.add_argument("--keep", action="store_true",
                   help="keep the archives' entries the folders do not replace")
    args = p.parse_args()
    docs, kept_rows = {}, []
    if args.keep:
        with gzip.open(f"{args.out}-benchmark.json.gz", "rt", encoding="utf-8") as f:
            docs = json.load(f)["benchmarks"]
        with gzip.open(f"{args.out}-runs.csv.gz", "rt", newline="", encoding="utf-8") as f:
            kept_rows = list(csv.DictReader(f))
    for path in sorted(glob.glob(os.path.join(args.benchmarks, "*.json"))):
        with open(path, encoding="utf-8") as f:
            docs[os.path.basename(path)[:-5]] = rounded(strip(json.load(f)))
    with gzip.open(f"{args.out}-benchmark.json.gz", "wt", encoding="utf-8") as f:
        json.dump({"format": "uavrelay-settings-benchmark", "version": 1,
                   "benchmarks": docs}, f)
    rows = []
    for run in sorted(glob.glob(os.path.join(args.runs, "*-s[0-9]*"))):
        if not os.path.isdir(run):
            continue
        with open(os.path.join(run, "episodes.csv"), encoding="utf-8") as f:
            rows += [{"run": os.path.basename(run), **r} for r in csv.DictReader(f)
                     if r.get("eval_return")]
    fresh = {r["run"] for r in rows}
    rows = [r for r in kept_rows if r["run"] not in fresh] + rows
    with gzip.open(f"{args.out}-runs.csv.gz", "wt", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"{len(docs)} benchmarks, {len(rows)} evaluation rows")


if __name__ == "__main__":
    main()
