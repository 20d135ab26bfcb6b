#!/usr/bin/env bash
# Instructions per skirt frame (issue 6's benchmark), load-independent: runs
# BM_SkirtFrame_Proposed_Euler/iterations:90 (60 settling + 90 timed frames, all through
# advance_cloth) under callgrind and prints each stage's inclusive instruction count per
# frame.  Usage: tools/cloth_callgrind.sh [BUILD_DIR] (default build).
set -euo pipefail
build=${1:-build}
out=$(mktemp /tmp/cloth_callgrind.XXXXXX)
valgrind --tool=callgrind --callgrind-out-file="$out" "$build/bench_cloth" \
  --benchmark_filter='BM_SkirtFrame_Proposed_Euler/iterations:90' >/dev/null 2>&1
callgrind_annotate --tree=caller --inclusive=yes "$out" 2>/dev/null | python3 -c '
import re, sys
stages = [("advance_cloth", "whole frame"), ("step_cloth", "dynamics + collision"),
          ("integrate_substep", "  integration substep"), ("constrain_elongated_edges", "  stretch constraint"),
          ("collide_cloth", "  collision substep"), ("smooth_cloth", "smoothing + tessellation"),
          ("controlled_normals", "  normal control"), ("control_edge_lengths", "  edge length control")]
calls, cost, pending = {}, {}, 0
for line in sys.stdin:
    m = re.match(r"\s*([\d,]+) \([^)]*\)\s+([<*>])\s+(.*)", line)
    if not m:
        pending = 0
        continue
    ir, kind, what = int(m.group(1).replace(",", "")), m.group(2), m.group(3)
    if kind == "<":  # a caller of the function on the next "*" line
        c = re.search(r"\((\d+)x\)", what)
        pending += int(c.group(1)) if c else 0
        continue
    if kind == "*":
        for name, _ in stages:
            # The function itself (callgrind also lists its inlined parts per header file).
            if re.search(r"kinedyn::%s\(" % name, what) and ir > cost.get(name, 0):
                cost[name], calls[name] = ir, pending
        pending = 0
frames = calls["advance_cloth"]
for name, label in stages:
    if name in cost:
        per = f"  ({calls[name] / frames:g} calls/frame)" if calls[name] else ""
        print(f"{label:34s} {cost[name] / frames:12,.0f} Ir/frame{per}")
'
rm -f "$out"
