"""A sidm JSON report or summary without its time_ms/total_ms objects (wall-clock times
differ between any two runs), with its output folder named OUT, keys sorted: what
outputs-identical.sh and assets-identical.sh compare.

    python3 scripts/untimed-json.py FILE.json OUT_DIR [KEY ...]   (KEYs dropped too)
"""
import json
import sys


def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if k not in ["time_ms", "total_ms"] + sys.argv[3:]}
    if isinstance(v, list):
        return [strip(x) for x in v]
    if isinstance(v, str):
        return v.replace(sys.argv[2], "OUT")
    return v


print(json.dumps(strip(json.load(open(sys.argv[1]))), sort_keys=True))
