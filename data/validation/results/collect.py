#!/usr/bin/python3
"""Copies a `granjump validate` results directory into data/validation/results/<name>/ for committing:
the tables, validation.json and each case's result.csv / simulate.json / measure.json / status.json, without
the particle snapshots and flux histories (size), with absolute paths of the machine that ran it rewritten
relative to the repository root (paths inside the results directory become relative to it).  Usage: data/validation/results/collect.py RESULTS_DIR NAME"""
import os
import shutil
import sys

src, name = sys.argv[1], sys.argv[2]
root = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", ".."))
dst = os.path.join(root, "data", "validation", "results", name)
os.makedirs(os.path.join(dst, "cases"), exist_ok=True)


def copy(a, b):
    with open(a) as f:
        text = f.read().replace(os.path.abspath(src) + os.sep, "").replace(root + os.sep, "")
    with open(b, "w") as f:
        f.write(text)


for fname in ("results.csv", "predictions.csv", "validation.json"):
    if os.path.exists(os.path.join(src, fname)):
        copy(os.path.join(src, fname), os.path.join(dst, fname))
for case in sorted(os.listdir(os.path.join(src, "cases"))):
    cdir = os.path.join(src, "cases", case)
    out = os.path.join(dst, "cases", case)
    if os.path.isdir(out):
        shutil.rmtree(out)
    os.makedirs(out)
    for fname in ("result.csv", "simulate.json", "measure.json", "status.json"):
        if fname == "status.json" and os.path.exists(os.path.join(cdir, "result.csv")):
            continue  # a stale failure of an earlier attempt, superseded by the result
        if os.path.exists(os.path.join(cdir, fname)):
            copy(os.path.join(cdir, fname), os.path.join(out, fname))
print(f"collected {src} into {os.path.relpath(dst, root)}")
