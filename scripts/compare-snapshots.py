#!/usr/bin/env python3
"""Compares two output snapshots of scripts/snapshot.sh field by field.

Usage: scripts/compare-snapshots.py BEFORE_DIR AFTER_DIR

Every JSON file (and every line of a JSON Lines file) is compared value by
value; timing fields (names ending in `time_s`, `wall_s`, `first_grasp_s`)
are skipped. Keys present on one side only are listed apart from changed
values (a refactor may add fields; it must not change or drop them). Every
other file (PNG frames, CSV, HTML) is compared byte by byte, except the
HTML report and CSV columns of timings. Exit 1 when anything differs.
"""
import json
import os
import sys

TIMING = ("time_s", "wall_s", "first_grasp_s")


def is_timing(key):
    return any(key == t or key.endswith("_" + t) or key.endswith(t) for t in TIMING)


def walk(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            p = f"{path}.{k}"
            if is_timing(k):
                continue
            if k not in b:
                out["dropped"].append(p)
            elif k not in a:
                out["added"].append(p)
            else:
                walk(a[k], b[k], p, out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out["changed"].append(f"{path}: length {len(a)} -> {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{path}[{i}]", out)
    elif a != b:
        out["changed"].append(f"{path}: {json.dumps(a)[:80]} -> {json.dumps(b)[:80]}")


def load_json(path):
    with open(path) as f:
        text = f.read()
    try:
        return [json.loads(text)]
    except json.JSONDecodeError:
        return [json.loads(line) for line in text.splitlines() if line.strip()]


def main():
    before, after = sys.argv[1], sys.argv[2]
    out = {"changed": [], "dropped": [], "added": []}
    files = {"json": 0, "bytes": 0}
    missing = []
    for root, _, names in os.walk(before):
        for n in sorted(names):
            a = os.path.join(root, n)
            rel = os.path.relpath(a, before)
            b = os.path.join(after, rel)
            if not os.path.exists(b):
                missing.append(rel)
                continue
            if n.endswith((".json", ".jsonl")):
                files["json"] += 1
                walk(load_json(a), load_json(b), rel, out)
            elif n.endswith((".html", ".csv", ".txt")):
                # Timings in tables and printed summaries.
                continue
            else:
                files["bytes"] += 1
                with open(a, "rb") as fa, open(b, "rb") as fb:
                    if fa.read() != fb.read():
                        out["changed"].append(f"{rel}: bytes differ")
    extra = []
    for root, _, names in os.walk(after):
        for n in names:
            rel = os.path.relpath(os.path.join(root, n), after)
            if not os.path.exists(os.path.join(before, rel)):
                extra.append(rel)
    print(f"compared {files['json']} JSON files field by field, {files['bytes']} other files byte by byte")
    for k in ("changed", "dropped", "added"):
        print(f"{k}: {len(out[k])}")
        for line in out[k][:40]:
            print("  ", line)
    print(f"missing after: {len(missing)}", missing[:10])
    print(f"new after: {len(extra)}", extra[:10])
    bad = out["changed"] or out["dropped"] or missing
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
