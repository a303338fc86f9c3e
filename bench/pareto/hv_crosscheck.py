#!/usr/bin/python3
"""Cross-checks the hypervolumes in DIR/pareto.json (quadtune's exact sweep,
tuner/pareto/hypervolume.hpp) against Optuna 3.1's independent WFG implementation, for the
first seed of quadtune's NSGA-II on every problem at its smallest budget.
  bench/pareto/hv_crosscheck.py [DIR]   (default bench/results/pareto; writes DIR/hv_crosscheck.txt)"""
import json
import os
import sys

import numpy as np
from optuna._hypervolume import WFG

d = sys.argv[1] if len(sys.argv) > 1 else "bench/results/pareto"
lines = []
for p in json.load(open(os.path.join(d, "pareto.json")))["problems"]:
    b = min(p["budgets"], key=lambda x: x["budget"])
    m = [x for x in b["methods"] if x["method"] == "nsga2"][0]
    f = json.load(open(os.path.join(d, "runs", "%s-b%d" % (p["problem"], b["budget"]), "nsga2-seed%d.json" % m["seeds"][0])))
    ours = m["hypervolume"][0]
    wfg = WFG().compute(np.array(f["front"]), np.array(p["reference"]))
    lines.append("%-8s b%-6d seed %d: quadtune %.17g, Optuna WFG %.17g, relative difference %.1e"
                 % (p["problem"], b["budget"], m["seeds"][0], ours, wfg, abs(ours - wfg) / max(abs(wfg), 1e-300)))
open(os.path.join(d, "hv_crosscheck.txt"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
