#!/usr/bin/python3
"""Optuna tuning a quadtune job through `quadtune evaluate` (docs/optimizers.md#quadtune-as-an-objective).

An example, not run by CI. Needs Debian's python3-optuna (apt-get install python3-optuna) and a
built quadtune. From the repository root:

    scripts/optuna_evaluate.py --job data/jobs/quick-pc-p2p.toml --batches 20 --batch 8

One `quadtune evaluate --chunk BATCH` process serves the whole study as a pipe: each batch of
trials (Optuna's ask/tell) is written as one chunk, evaluated in parallel on the job's cases,
and its answers are read back (in input order) before the next batch is asked for.
"""
import argparse
import json
import subprocess

import optuna


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--job", default="data/jobs/quick-pc-p2p.toml")
    ap.add_argument("--quadtune", default="build/quadtune")
    ap.add_argument("--batches", type=int, default=20)
    ap.add_argument("--batch", type=int, default=8)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()

    space = json.loads(subprocess.run([args.quadtune, "evaluate", "--job", args.job, "--space"],
                                      capture_output=True, text=True, check=True).stdout)
    study = optuna.create_study(sampler=optuna.samplers.TPESampler(seed=args.seed))
    ev = subprocess.Popen([args.quadtune, "evaluate", "--job", args.job, "--chunk", str(args.batch)],
                          stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        for b in range(args.batches):
            trials = [study.ask() for _ in range(args.batch)]
            for t in trials:
                gains = {g["name"]: t.suggest_float(g["name"], g["lower"], g["upper"], log=g["scale"] == "log")
                         for g in space}
                ev.stdin.write(json.dumps({"id": t.number, "gains": gains}) + "\n")
            ev.stdin.flush()
            for t in trials:
                line = ev.stdout.readline()
                if not line:
                    raise SystemExit(f"quadtune evaluate stopped (exit {ev.wait()}); its error is above")
                res = json.loads(line)
                assert res["id"] == t.number
                study.tell(t, res["cost"])
            print(f"batch {b + 1}: best {study.best_value:.6g}")
    finally:
        ev.stdin.close()
        ev.wait()
    print(json.dumps({"best_cost": study.best_value, "best_gains": study.best_params}, indent=1))


if __name__ == "__main__":
    main()
