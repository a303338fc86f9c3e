#!/usr/bin/python3
"""Whether quadtune's NSGA-II and a reference differ, cell by cell, beyond the seeds' noise.

  bench/pareto/rank_test.py DIR/pareto.json [--method nsga2] [--reference pagmo-nsga2]

For each (problem, budget) with runs of both methods (quadtune's: nsga2, or nsga2-hv for the
hypervolume survival) it prints a Markdown row: both medians,
A = P(quadtune's hypervolume > the reference's) over all pairs of runs (ties count 1/2;
0.5 = no difference; Vargha and Delaney's A), and the two-sided p-value of the Mann-Whitney
U test in its normal approximation with the tie correction left out (fine for the 5-25 runs per
method that bench-pareto makes, whose hypervolumes are all distinct). The medians alone
cannot tell two equal methods apart from two different ones at 5 seeds: a cell where
quadtune's median is below the reference's with A near 0.5 and a large p is a coin that fell
the wrong way, not a slower method. Written without scipy (not one of the project's packages).
"""
import argparse
import json
import math
import statistics


def vargha_delaney_and_p(a, b):
    pooled = sorted([(v, 0) for v in a] + [(v, 1) for v in b])
    ranks = [0.0] * len(pooled)
    i = 0
    while i < len(pooled):
        j = i
        while j + 1 < len(pooled) and pooled[j + 1][0] == pooled[i][0]:
            j += 1
        for k in range(i, j + 1):
            ranks[k] = (i + j) / 2 + 1  # tied values share their mean rank
        i = j + 1
    n1, n2 = len(a), len(b)
    u = sum(r for r, (_, who) in zip(ranks, pooled) if who == 0) - n1 * (n1 + 1) / 2
    z = (u - n1 * n2 / 2) / math.sqrt(n1 * n2 * (n1 + n2 + 1) / 12)
    return u / (n1 * n2), math.erfc(abs(z) / math.sqrt(2))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("report", help="pareto.json written by quadtune bench-pareto")
    ap.add_argument("--method", default="nsga2", help="quadtune's method: nsga2 (default) or nsga2-hv")
    ap.add_argument("--reference", default="pagmo-nsga2", help="the method to compare with (default pagmo-nsga2)")
    args = ap.parse_args()
    with open(args.report) as f:
        report = json.load(f)
    print("| problem | budget | %s median | %s median | A | p |" % (args.method, args.reference))
    print("|---|---:|---:|---:|---:|---:|")
    for problem in report["problems"]:
        for cell in problem["budgets"]:
            runs = {m["method"]: m["hypervolume"] for m in cell["methods"]}
            if args.method not in runs or args.reference not in runs:
                continue
            q, r = runs[args.method], runs[args.reference]
            a, p = vargha_delaney_and_p(q, r)
            print("| %s | %d | %.4g | %.4g | %.2f | %.2g |" % (problem["problem"], cell["budget"],
                                                               statistics.median(q), statistics.median(r), a, p))


if __name__ == "__main__":
    main()
