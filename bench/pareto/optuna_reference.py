#!/usr/bin/python3
"""Optuna's NSGA-II and TPE samplers as references for quadtune's NSGA-II (issue 28 item 4,
bench/results/pareto/pareto.md): on ZDT1-3 (n = 30) and DTLZ2 (m = 3, n = 12) in Python
directly, and on the two Pareto jobs of data/jobs/bench/ through one long-lived
`quadtune evaluate --job J --chunk N` process per run.

  bench/pareto/optuna_reference.py --quadtune build/quadtune [--out DIR] [--problems ...]
      [--budgets 1000,5000,20000] [--seeds 5] [--samplers nsga2,tpe] [--max-run-minutes 20]

Each run (problem, sampler, budget, seed k) writes DIR/runs/<problem>-b<budget>/optuna-<sampler>-seed<k>.json
in quadtune-pareto-run/1 (tuner/benchmark/pareto_benchmark.hpp), atomically (a temporary file,
then a rename), and a run whose file is whole is not run again. The run is the one quadtune's
NSGA-II gets: the same population N per problem and budget (4 ceil((10 + 2 n) / 4), at most
4 floor(budget / 100) and at least 8), N floor(budget / N)
trials asked a population at a time (ask N, evaluate them as one chunk, tell N), no start point,
and as its front the non-dominated feasible trials of the whole study. Samplers: Optuna 3.1's
NSGAIISampler(population_size=N, seed=k) with its defaults otherwise (uniform crossover,
crossover probability 0.9, mutation by resampling with probability 1 / n), and
TPESampler(seed=k) with its defaults (multi-objective TPE). Gains are suggested on the job's
scale (log for the default bounds). A quadtune candidate that a single-objective job would
penalise (Theorem 1, a divergence, a broken run limit) is infeasible: constraints_func returns
its violation (> 0 infeasible), as `quadtune evaluate` reports it.

TPE's cost per trial grows with the trials already told. Before a TPE run the script times the
sampler's ask/tell alone on a throw-away study (the mean of trials 101-120, objective
values from a test function of as many objectives), extrapolates linearly in the trials told, and when the run would take longer
than --max-run-minutes, it writes optuna-tpe.skipped.json with the measured time per trial
instead of running it.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np
import optuna

optuna.logging.set_verbosity(optuna.logging.WARNING)

TEST_FUNCTIONS = {"zdt1": (30, 2), "zdt2": (30, 2), "zdt3": (30, 2), "dtlz2": (12, 3)}
JOB_PROBLEMS = ("pc-p2p", "sc-helix")


def population_for(dim, budget):
    """nsga2_default_population: 4 ceil((10 + 2 dim) / 4), at most 4 floor(budget / 100) (room for
    25 generations) and at least 8."""
    return max(8, min(4 * ((10 + 2 * dim + 3) // 4), 4 * (budget // 100)))


def test_function(name, x):
    """The formulas of tuner/benchmark/mo_test_functions.hpp (written again from the papers)."""
    x = np.asarray(x, dtype=float)
    if name.startswith("zdt"):
        n = len(x)
        g = 1.0 + 9.0 * x[1:].sum() / (n - 1)
        f1 = x[0]
        r = f1 / g
        if name == "zdt1":
            h = 1.0 - math.sqrt(r)
        elif name == "zdt2":
            h = 1.0 - r * r
        else:
            h = 1.0 - math.sqrt(r) - r * math.sin(10.0 * math.pi * f1)
        return [float(f1), float(g * h)]
    m = 3
    g = float(((x[m - 1:] - 0.5) ** 2).sum())
    t = x[: m - 1] * math.pi / 2
    return [(1 + g) * math.cos(t[0]) * math.cos(t[1]), (1 + g) * math.cos(t[0]) * math.sin(t[1]),
            (1 + g) * math.sin(t[0])]


class JobEvaluator:
    """One `quadtune evaluate --chunk N` process for a whole run: a chunk per population."""

    def __init__(self, quadtune, job, chunk):
        space = subprocess.run([quadtune, "evaluate", "--job", job, "--space"], capture_output=True, text=True,
                               check=True).stdout
        self.space = json.loads(space)
        self.chunk = chunk
        self.proc = subprocess.Popen([quadtune, "evaluate", "--job", job, "--chunk", str(chunk), "--threads", "0"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)
        self.objectives = None

    def evaluate(self, gain_dicts):
        # A short last chunk is answered only at the end of input: send whole chunks.
        assert len(gain_dicts) == self.chunk, "a run asks whole populations"
        for i, g in enumerate(gain_dicts):
            self.proc.stdin.write(json.dumps({"id": i, "gains": g}) + "\n")
        self.proc.stdin.flush()
        out = []
        for _ in gain_dicts:
            line = self.proc.stdout.readline()
            if not line:
                raise RuntimeError("quadtune evaluate ended early (exit %s)" % self.proc.poll())
            a = json.loads(line)
            if self.objectives is None:
                self.objectives = list(a["objectives"].keys())
            out.append(([a["objectives"][k] for k in self.objectives], a["violation"]))
        return out

    def close(self):
        self.proc.stdin.close()
        self.proc.wait()


def nondominated(points):
    """Non-dominated points (minimisation), duplicates once, sorted lexicographically. In that
    order no point is dominated by a later one, so each is compared with the kept ones only."""
    pts = sorted(set(tuple(p) for p in points))
    if not pts:
        return []
    keep = np.empty((0, len(pts[0])))
    for p in pts:
        a = np.asarray(p)
        if len(keep) and np.any(np.all(keep <= a, axis=1) & np.any(keep < a, axis=1)):
            continue
        keep = np.vstack([keep, a])
    return keep.tolist()


def make_sampler(kind, population, seed, constrained):
    cf = (lambda t: [t.user_attrs["violation"]]) if constrained else None
    if kind == "nsga2":
        return optuna.samplers.NSGAIISampler(population_size=population, seed=seed, constraints_func=cf)
    return optuna.samplers.TPESampler(seed=seed, constraints_func=cf)


def run_once(problem, kind, budget, seed, quadtune, jobs_dir, seconds_limit=None):
    """One study; returns the run file's dict (or None when seconds_limit is passed)."""
    if problem in TEST_FUNCTIONS:
        dim, m = TEST_FUNCTIONS[problem]
        names = ["x%d" % i for i in range(dim)]
        space = None
        evaluator = None
    else:
        evaluator = None
        space = json.loads(subprocess.run([quadtune, "evaluate", "--job",
                                           os.path.join(jobs_dir, "pareto-%s.toml" % problem), "--space"],
                                          capture_output=True, text=True, check=True).stdout)
        dim = len(space)
        m = None
    population = population_for(dim, budget)
    trials_total = population * (budget // population)
    if problem not in TEST_FUNCTIONS:
        evaluator = JobEvaluator(quadtune, os.path.join(jobs_dir, "pareto-%s.toml" % problem), population)
        m = 2 if problem == "pc-p2p" else 3
    sampler = make_sampler(kind, population, seed, evaluator is not None)
    study = optuna.create_study(directions=["minimize"] * m, sampler=sampler)
    t0 = time.monotonic()
    objectives = ["f%d" % (j + 1) for j in range(m)]
    feasible_values = []
    try:
        told = 0
        while told < trials_total:
            trials = [study.ask() for _ in range(population)]
            if evaluator is None:
                xs = [[t.suggest_float(n, 0.0, 1.0) for n in names] for t in trials]
                results = [(test_function(problem, x), 0.0) for x in xs]
            else:
                gains = [{g["name"]: t.suggest_float(g["name"], g["lower"], g["upper"], log=g["scale"] == "log")
                          for g in space} for t in trials]
                results = evaluator.evaluate(gains)
            for t, (values, violation) in zip(trials, results):
                t.set_user_attr("violation", violation)
                study.tell(t, values)
                if violation <= 0.0:
                    feasible_values.append(values)
            told += population
            if seconds_limit is not None and time.monotonic() - t0 > seconds_limit:
                return None
        if evaluator is not None:
            objectives = evaluator.objectives
    finally:
        if evaluator is not None:
            evaluator.close()
    wall = time.monotonic() - t0
    return {"schema": "quadtune-pareto-run/1", "problem": problem, "method": "optuna-" + kind, "budget": budget,
            "seed": seed, "population": population, "evaluations": trials_total, "objectives": objectives,
            "front": nondominated(feasible_values), "wall_s": wall}


def dimension_and_objectives(problem, quadtune, jobs_dir):
    if problem in TEST_FUNCTIONS:
        return TEST_FUNCTIONS[problem]
    space = json.loads(subprocess.run([quadtune, "evaluate", "--job", os.path.join(jobs_dir, "pareto-%s.toml" % problem),
                                       "--space"], capture_output=True, text=True, check=True).stdout)
    return (len(space), 2 if problem == "pc-p2p" else 3)


def tpe_seconds_per_trial(problem, budget, quadtune, jobs_dir):
    """TPE's own ask/tell cost near trial min(budget, 120): the mean over the last 20 trials of
    a throw-away study on the test function of the same objective count (the sampler's cost
    does not depend on what the objective is, only on the trials and their dimension)."""
    dim = TEST_FUNCTIONS[problem][0] if problem in TEST_FUNCTIONS else \
        len(json.loads(subprocess.run([quadtune, "evaluate", "--job", os.path.join(jobs_dir, "pareto-%s.toml" % problem),
                                       "--space"], capture_output=True, text=True, check=True).stdout))
    proxy = problem if problem in TEST_FUNCTIONS else ("zdt1" if problem == "pc-p2p" else "dtlz2")
    pdim = TEST_FUNCTIONS[proxy][0]
    n = min(budget, 120)
    study = optuna.create_study(directions=["minimize"] * TEST_FUNCTIONS[proxy][1],
                                sampler=optuna.samplers.TPESampler(seed=0))
    stamps = []
    for i in range(n):
        t0 = time.monotonic()
        t = study.ask()
        x = [t.suggest_float("x%d" % k, 0.0, 1.0) for k in range(dim)]
        study.tell(t, test_function(proxy, (x + [0.5] * pdim)[:pdim]))
        if i >= n - 20:
            stamps.append(time.monotonic() - t0)
    return n, sum(stamps) / len(stamps)


def write_atomically(path, obj):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(json.dumps(obj) + "\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def whole(path, problem, method, budget, seed, population):
    """Whether the file is this run's, made with the population the rule gives now."""
    try:
        with open(path) as f:
            j = json.load(f)
        return (j["schema"] == "quadtune-pareto-run/1" and j["problem"] == problem and j["method"] == method
                and j["budget"] == budget and j["seed"] == seed and j["population"] == population
                and isinstance(j["front"], list))
    except (OSError, ValueError, KeyError):
        return False


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quadtune", default="build/quadtune")
    ap.add_argument("--jobs", default=os.path.join(os.path.dirname(__file__), "..", "..", "data", "jobs", "bench"))
    ap.add_argument("--out", default="bench/results/pareto")
    ap.add_argument("--problems", default="zdt1,zdt2,zdt3,dtlz2,pc-p2p,sc-helix")
    ap.add_argument("--budgets", default="1000,5000,20000")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--samplers", default="nsga2,tpe")
    ap.add_argument("--max-run-minutes", type=float, default=20.0)
    a = ap.parse_args()
    command = "bench/pareto/optuna_reference.py " + " ".join(sys.argv[1:])
    os.makedirs(a.out, exist_ok=True)
    cmds = os.path.join(a.out, "commands.txt")
    known = open(cmds).read().splitlines() if os.path.exists(cmds) else []
    if command not in known:
        with open(cmds, "a") as f:
            f.write(command + "\n")
    tpe_cost = {}
    for problem in a.problems.split(","):
        if problem not in TEST_FUNCTIONS and problem not in JOB_PROBLEMS:
            sys.exit("optuna_reference: --problems: %r is not a problem; expected %s" %
                     (problem, ", ".join(list(TEST_FUNCTIONS) + list(JOB_PROBLEMS))))
        for budget in [int(b) for b in a.budgets.split(",")]:
            folder = os.path.join(a.out, "runs", "%s-b%d" % (problem, budget))
            population = population_for(dimension_and_objectives(problem, a.quadtune, a.jobs)[0], budget)
            for kind in a.samplers.split(","):
                method = "optuna-" + kind
                if kind == "tpe":
                    pending = [s for s in range(1, a.seeds + 1)
                               if not whole(os.path.join(folder, "%s-seed%d.json" % (method, s)), problem, method,
                                            budget, s, population)]
                    if pending and os.path.exists(os.path.join(folder, method + ".skipped.json")):
                        print("optuna_reference: %s at %d: TPE left out before (%s)" % (
                            problem, budget, method + ".skipped.json"), file=sys.stderr, flush=True)
                        continue
                    if pending:
                        # The sampler's cost depends on the trials, the dimension and the objective
                        # count only: measured once per (dimension, objectives), for every budget.
                        key = dimension_and_objectives(problem, a.quadtune, a.jobs)
                        if key not in tpe_cost:
                            tpe_cost[key] = tpe_seconds_per_trial(problem, 120, a.quadtune, a.jobs)
                        n, per = tpe_cost[key]
                        # The cost per trial grows about linearly with the trials told, so a run's
                        # sampler time is about budget / 2 x the cost near trial `budget`, which is
                        # (budget / n) x the cost measured near trial n.
                        estimate = per * (budget / n) * budget / 2
                        print("optuna_reference: %s at %d: TPE %.3f s per trial near trial %d, run about %.0f min"
                              % (problem, budget, per, n, estimate / 60), file=sys.stderr, flush=True)
                        if estimate > a.max_run_minutes * 60:
                            write_atomically(os.path.join(folder, method + ".skipped.json"), {
                                "problem": problem, "method": method, "budget": budget,
                                "reason": "not run: TPE's ask/tell took %.3f s per trial near trial %d on this machine "
                                          "(load average %.1f on its cores while measured), so a run of %d trials would "
                                          "take about %.0f min (over %.0f min)"
                                          % (per, n, os.getloadavg()[0], budget, estimate / 60, a.max_run_minutes)})
                            continue
                for seed in range(1, a.seeds + 1):
                    path = os.path.join(folder, "%s-seed%d.json" % (method, seed))
                    if whole(path, problem, method, budget, seed, population):
                        print("optuna_reference: %s at %d, %s seed %d: read back" % (problem, budget, method, seed),
                              file=sys.stderr, flush=True)
                        continue
                    run = run_once(problem, kind, budget, seed, a.quadtune, a.jobs)
                    write_atomically(path, run)
                    print("optuna_reference: %s at %d, %s seed %d: %d front points in %.1f s"
                          % (problem, budget, method, seed, len(run["front"]), run["wall_s"]),
                          file=sys.stderr, flush=True)


if __name__ == "__main__":
    main()
