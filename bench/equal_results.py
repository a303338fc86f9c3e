#!/usr/bin/env python3
"""Compare `quadtune simulate --json` of two builds over the runs a hot-path change must not move.

usage: bench/equal_results.py BEFORE_QUADTUNE AFTER_QUADTUNE [--runs quick|full|nominal|effects]

72 runs (full): 4 controllers x p2p/helix x NT/T x nominal/perturbed x default/paper profile,
plus the untuned gains x nominal/perturbed with clipped actuators. nominal: the 36 nominal ones.
effects: 24 runs of the perturbed plant without noise, with a rotor lag, a delay or both
(results that do not depend on the noise draws). Prints the largest relative
difference of L, L_rms and the objective, of any numeric field, and the largest absolute one
among fields below 1e-9 (rounding-level RMS errors); exits 1 if a status, step count or
counter differs. `wall_s` is ignored.
"""
import itertools
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor


def runs(kind):
    ctrls = ["pc", "wc", "mc", "sc"]
    if kind == "effects":
        # The effects whose results do not depend on the noise draws: the perturbed plant
        # without noise, with the rotor lag, a delay, both.
        for c, task, extra in itertools.product(
                ctrls, ["p2p", "helix"], [["--rotor-tau=0.01"], ["--delay=0.001"], ["--rotor-tau=0.005", "--delay=0.001"]]):
            yield [f"--controller={c}", f"--task={task}", "--traj=T", "--scenario=perturbed", "--noise=off", *extra]
        return
    for c, task, traj, sc, prof in itertools.product(
            ctrls, ["p2p", "helix"], ["NT", "T"], ["nominal", "perturbed"], ["default", "paper"]):
        if kind == "quick" and (task, traj, prof) != ("p2p", "T", "default"):
            continue
        if kind == "nominal" and sc != "nominal":
            continue
        yield [f"--controller={c}", f"--task={task}", f"--traj={traj}", f"--scenario={sc}",
               f"--profile={prof}"]
    if kind in ("full", "nominal"):
        for c, sc in itertools.product(ctrls, ["nominal", "perturbed"]):
            if kind == "nominal" and sc != "nominal":
                continue
            yield [f"--controller={c}", f"--gains=data/gains/untuned/{c}.json", "--actuator=clipped",
                   f"--scenario={sc}", "--traj=NT"]


def flatten(d, prefix=""):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from flatten(v, prefix + k + ".")
        else:
            yield prefix + k, v


def simulate(binary, args):
    out = subprocess.run([binary, "simulate", "--json", *args], check=True, capture_output=True, text=True)
    return dict(flatten(json.loads(out.stdout)))


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    before, after = sys.argv[1], sys.argv[2]
    kind = sys.argv[4] if len(sys.argv) > 4 and sys.argv[3] == "--runs" else "full"
    all_runs = list(runs(kind))
    with ThreadPoolExecutor(2) as pool:
        a = list(pool.map(lambda r: simulate(before, r), all_runs))
        b = list(pool.map(lambda r: simulate(after, r), all_runs))
    max_l = (0.0, "")
    max_any = (0.0, "")
    max_tiny = (0.0, "")
    mismatched = []
    for args, x, y in zip(all_runs, a, b):
        name = " ".join(s.split("=")[1] for s in args)
        for k, v in x.items():
            if k == "wall_s":
                continue
            w = y.get(k)
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                if v != w:
                    mismatched.append(f"{name} {k}: {v} vs {w}")
                continue
            if isinstance(v, int) and k not in ("seed",):
                if v != w:
                    mismatched.append(f"{name} {k}: {v} vs {w}")
                continue
            d = abs(v - w)
            if abs(v) < 1e-9:
                if d > max_tiny[0]:
                    max_tiny = (d, f"{name} {k}: {v!r} vs {w!r}")
                continue
            rel = d / abs(v)
            if k in ("L", "L_rms", "objective_value") and rel > max_l[0]:
                max_l = (rel, f"{name} {k}: {v!r} vs {w!r}")
            if rel > max_any[0]:
                max_any = (rel, f"{name} {k}: {v!r} vs {w!r}")
    print(f"{len(all_runs)} runs, quadtune simulate --json, {before} vs {after}")
    print(f"max rel diff L/L_rms/objective: {max_l[0]:.3g}  {max_l[1]}")
    print(f"max rel diff any field:         {max_any[0]:.3g}  {max_any[1]}")
    print(f"fields below 1e-9, max abs diff: {max_tiny[0]:.3g}  {max_tiny[1]}")
    print(f"statuses, counts, strings differing: {len(mismatched)}")
    for m in mismatched[:20]:
        print("  " + m)
    return 1 if mismatched else 0


if __name__ == "__main__":
    sys.exit(main())
