#!/usr/bin/python3
"""Cross-check quadtune's CMA-ES against an independent implementation.

The reference is Debian's python3-cmaes (the `cmaes` library, CyberAgent AI Lab), which
follows the same tutorial (Hansen, arXiv:1604.00772). It is not a test dependency; install it
with

    apt-get install python3-cmaes python3-numpy

and run, from the repository root, after building:

    nice -n 10 bench/cmaes_crosscheck.py --quadtune build/quadtune \
        --write bench/results/cmaes_crosscheck.md

Both optimizers minimise the same functions on the same unit cube (tuner/benchmark/test_functions.hpp:
x = lower + u (upper - lower), minimum moved by --shift of the half-width), from the cube's
centre with sigma0 = 0.2 (unit-cube coordinates) and the default population
4 + floor(3 ln n), without restarts (the reference has none of its own), until the best cost
reaches --target or --max-evals is spent; the evaluations are counted in whole generations for
both. A run that ends before the target (its own termination criteria or the cap) counts as a
failure, i.e. +infinity in the median. quadtune with its default BIPOP restarts is reported
alongside. The reference handles the bounds by resampling (up to 100 times, then clipping);
quadtune mirrors; with the minimum inside the cube the difference is small.

Prints a Markdown report (and writes it with --write); exit 1 when a median of ours exceeds
--ratio times the reference's.
"""
import argparse
import datetime
import json
import math
import platform
import statistics
import subprocess
import sys

import numpy as np

try:
    import cmaes
except ImportError:  # pragma: no cover
    sys.exit("cmaes_crosscheck.py: the reference needs python3-cmaes (apt-get install python3-cmaes)")

DOMAINS = {"sphere": (-5.12, 5.12), "ellipsoid": (-5.12, 5.12), "rosenbrock": (-5.0, 10.0)}


def make_function(name, dim, shift_fraction):
    lo, hi = DOMAINS[name]
    shift = np.full(dim, shift_fraction * 0.5 * (hi - lo))
    scale = 10.0 ** (6.0 * np.arange(dim) / (dim - 1)) if dim > 1 else np.ones(1)

    def f(u):
        y = lo + (hi - lo) * np.asarray(u) - shift
        if name == "sphere":
            return float(np.sum(y * y))
        if name == "ellipsoid":
            return float(np.sum(scale * y * y))
        a = y[1:] - y[:-1] ** 2
        b = 1.0 - y[:-1]
        return float(np.sum(100.0 * a * a + b * b))

    return f


def run_reference(name, dim, seed, args):
    f = make_function(name, dim, args.shift)
    bounds = np.array([[0.0, 1.0]] * dim)
    opt = cmaes.CMA(mean=np.full(dim, 0.5), sigma=args.sigma0, bounds=bounds, seed=seed)
    evals, best = 0, math.inf
    while evals + opt.population_size <= args.max_evals:
        sols = []
        for _ in range(opt.population_size):
            x = opt.ask()
            v = f(x)
            best = min(best, v)
            sols.append((x, v))
        evals += len(sols)
        opt.tell(sols)
        if best <= args.target:
            return evals, best
        if opt.should_stop():
            break
    return math.inf, best


def run_ours(name, dim, seed, args, restarts):
    cmd = [args.quadtune, "optimize-test", "--function", name, "--dim", str(dim), "--algorithm", "cmaes",
           "--evals", str(args.max_evals), "--seed", str(seed), "--target", repr(args.target),
           "--shift", repr(args.shift), "--option", f"sigma0={args.sigma0!r}", "--option", f"restarts={restarts}",
           "--threads", "1"]
    out = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    ok = out["best_f"] <= args.target
    return (out["evals"] if ok else math.inf), out["best_f"]


def median(values):
    return statistics.median(values)  # +inf entries sort last


def fmt(v):
    return "–" if math.isinf(v) else f"{v:.0f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quadtune", default="build/quadtune")
    ap.add_argument("--dim", type=int, default=10)
    ap.add_argument("--seeds", type=int, default=11)
    ap.add_argument("--target", type=float, default=1e-8)
    ap.add_argument("--max-evals", type=int, default=60000)
    ap.add_argument("--sigma0", type=float, default=0.2)
    ap.add_argument("--shift", type=float, default=0.3)
    ap.add_argument("--ratio", type=float, default=1.5, help="allowed ours/reference ratio of the medians")
    ap.add_argument("--functions", default="sphere,ellipsoid,rosenbrock")
    ap.add_argument("--write", help="also write the Markdown report to this file")
    args = ap.parse_args()

    rows, ok = [], True
    per_seed = []
    for name in args.functions.split(","):
        ours, ref, bipop = [], [], []
        for seed in range(1, args.seeds + 1):
            o, ob = run_ours(name, args.dim, seed, args, "none")
            b, bb = run_ours(name, args.dim, seed, args, "bipop")
            r, rb = run_reference(name, args.dim, seed, args)
            ours.append(o)
            bipop.append(b)
            ref.append(r)
            per_seed.append((name, seed, o, ob, b, r, rb))
            print(f"{name} seed {seed}: ours {fmt(o)} ({ob:.3g}), ours+bipop {fmt(b)}, reference {fmt(r)} ({rb:.3g})",
                  file=sys.stderr)
        mo, mr, mb = median(ours), median(ref), median(bipop)
        ratio = mo / mr if math.isfinite(mo) and math.isfinite(mr) else math.inf
        passed = ratio <= args.ratio
        ok = ok and passed
        rows.append((name, mo, sum(map(math.isfinite, ours)), mr, sum(map(math.isfinite, ref)), ratio, mb,
                     sum(map(math.isfinite, bipop)), passed))

    cpu = "unknown"
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines():
            if line.startswith("Model name"):
                cpu = line.split(":", 1)[1].strip()
    except OSError:
        pass
    n = args.seeds
    md = [
        "# CMA-ES cross-check against python3-cmaes",
        "",
        f"Median evaluations to reach f <= {args.target:g} over {n} seeds (1..{n}), {args.dim}-D, from the",
        f"cube's centre, sigma0 = {args.sigma0:g}, default population, minimum moved by {args.shift:g} of the",
        "half-width; a failure (the run's own termination or the cap of "
        f"{args.max_evals} evaluations) counts as +inf. Target: ours within {args.ratio:g}x of the reference.",
        "",
        "| function | quadtune cmaes, no restarts (reached) | python3-cmaes (reached) | ratio | within "
        f"{args.ratio:g}x | quadtune cmaes, BIPOP (reached) |",
        "|---|---:|---:|---:|---|---:|",
    ]
    for name, mo, so, mr, sr, ratio, mb, sb, passed in rows:
        md.append(f"| {name} | {fmt(mo)} ({so}/{n}) | {fmt(mr)} ({sr}/{n}) | "
                  f"{'–' if math.isinf(ratio) else f'{ratio:.2f}'} | {'yes' if passed else 'NO'} | {fmt(mb)} ({sb}/{n}) |")
    md += [
        "",
        "Per seed (evaluations; – = not reached):",
        "",
        "| function | seed | quadtune, no restarts | quadtune, BIPOP | python3-cmaes |",
        "|---|---:|---:|---:|---:|",
    ]
    for name, seed, o, ob, b, r, rb in per_seed:
        md.append(f"| {name} | {seed} | {fmt(o)} | {fmt(b)} | {fmt(r)} |")
    md += [
        "",
        "Command (from the repository root, after `apt-get install python3-cmaes python3-numpy`):",
        "",
        "    " + "nice -n 10 " + " ".join(sys.argv),
        "",
        f"Machine: {cpu}; {platform.system()} {platform.release()}; python {platform.python_version()}, "
        f"numpy {np.__version__}, cmaes {cmaes.__version__}; {datetime.date.today().isoformat()}.",
        "",
    ]
    text = "\n".join(md)
    print(text)
    if args.write:
        with open(args.write, "w") as fh:
            fh.write(text)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
