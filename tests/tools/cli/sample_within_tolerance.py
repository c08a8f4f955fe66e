#!/usr/bin/env python3
"""sample_within_tolerance.py FAST.json REFERENCE.json

Compares two outputs of `niff2 sample` (shared/spec/CLI.md): the same files, frames and nodes in
the same order, 16 finite numbers a world matrix on both sides, and every fast entry within
SEMANTICS §7's 1e-4·max(1, |reference|) of the reference's (the rule of testlib/tolerance.hpp).
Exit 0 when they agree, 1 with the first difference on stderr."""
import json
import math
import sys


def fail(message):
    print(f"sample_within_tolerance: {message}", file=sys.stderr)
    sys.exit(1)


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    with open(sys.argv[1]) as f:
        fast = json.load(f)
    with open(sys.argv[2]) as f:
        ref = json.load(f)
    if fast.get("files") != ref.get("files"):
        fail(f"files differ: {fast.get('files')} vs {ref.get('files')}")
    if len(fast["frames"]) != len(ref["frames"]) or not ref["frames"]:
        fail(f"{len(fast['frames'])} frames vs {len(ref['frames'])}")
    worst, where, compared = 0.0, "", 0
    for ff, rf in zip(fast["frames"], ref["frames"]):
        if ff["frame"] != rf["frame"] or len(ff["nodes"]) != len(rf["nodes"]):
            fail(f"frame {ff['frame']} ({len(ff['nodes'])} nodes) vs {rf['frame']} ({len(rf['nodes'])})")
        for fn, rn in zip(ff["nodes"], rf["nodes"]):
            ident = [(fn.get(k), rn.get(k)) for k in ("file", "list", "index", "name")]
            if any(a != b for a, b in ident):
                fail(f"frame {ff['frame']}: node {ident}")
            fw, rw = fn["world"], rn["world"]
            if len(fw) != 16 or len(rw) != 16:
                fail(f"frame {ff['frame']} node {fn['name']!r}: {len(fw)} and {len(rw)} numbers")
            for k, (x, r) in enumerate(zip(fw, rw)):
                if not isinstance(x, (int, float)) or not isinstance(r, (int, float)) \
                        or not math.isfinite(x) or not math.isfinite(r):
                    fail(f"frame {ff['frame']} node {fn['name']!r} entry {k}: {x} vs {r}")
                excess = abs(x - r) / (1e-4 * max(1.0, abs(r)))
                compared += 1
                if excess > worst:
                    worst, where = excess, f"frame {ff['frame']} node {fn['name']!r} entry {k}: fast {x} reference {r}"
    if worst > 1:
        fail(f"{where} ({worst:.3g} times the tolerance)")
    print(f"{compared} entries within the tolerance (worst {worst:.3g} of it)")


main()
