#!/usr/bin/env python3
"""The evidence page of a px4 tuning run (docs/px4/README.md): PX4's x500 defaults and the tuned
set side by side on the four px4 tasks, nominal and over the job's held-out draws, with step
responses, the validation's failure bound and the .params diff.

    python3 scripts/px4_evidence.py --quadtune build/quadtune --job data/jobs/px4-x500-robust.toml \
        --run runs/px4-x500-robust --out docs/px4

Every number comes from `quadtune simulate` (nominal runs and, with --job --validation-run I,
run I of the job's held-out set) and from the run's best.json and validation.json.
"""
import argparse
import csv
import io
import json
import os
import statistics
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

TASKS = ["px4-hover", "px4-step", "px4-p2p", "px4-helix"]


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit {r.returncode}\n{r.stderr}")
    return r.stdout


def simulate(q, gains, task, csv_path=None):
    cmd = [q, "simulate", "--controller", "px4", "--task", task, "--json"]
    if gains:
        cmd += ["--gains", gains]
    if csv_path:
        cmd += ["--csv", csv_path]
    return json.loads(run(cmd))


def held_out(q, job, gains, i, runs):
    cmd = [q, "simulate", "--job", job, "--validation-run", str(i), "--validation-runs", str(runs), "--json"]
    if gains:
        cmd += ["--gains", gains]
    return json.loads(run(cmd))


def svg_plot(title, ylabel, series, path, width=640, height=220):
    """series: list of (label, colour, xs, ys)."""
    xs_all = [x for _, _, xs, _ in series for x in xs]
    ys_all = [y for _, _, _, ys in series for y in ys]
    x0, x1 = min(xs_all), max(xs_all)
    y0, y1 = min(ys_all), max(ys_all)
    if y1 - y0 < 1e-12:
        y0, y1 = y0 - 1, y1 + 1
    pad = 0.05 * (y1 - y0)
    y0, y1 = y0 - pad, y1 + pad
    L, R, T, B = 60, 10, 24, 30

    def px(x):
        return L + (x - x0) / (x1 - x0) * (width - L - R)

    def py(y):
        return T + (y1 - y) / (y1 - y0) * (height - T - B)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" font-size="11">',
           f'<rect width="{width}" height="{height}" fill="white"/>',
           f'<text x="{L}" y="15" font-size="12">{title}</text>',
           f'<line x1="{L}" y1="{height-B}" x2="{width-R}" y2="{height-B}" stroke="#888"/>',
           f'<line x1="{L}" y1="{T}" x2="{L}" y2="{height-B}" stroke="#888"/>',
           f'<text x="{L-4}" y="{py(y1)+4:.1f}" text-anchor="end">{y1:.3g}</text>',
           f'<text x="{L-4}" y="{py(y0)+4:.1f}" text-anchor="end">{y0:.3g}</text>',
           f'<text x="{L}" y="{height-12}">{x0:g} s</text>',
           f'<text x="{width-R}" y="{height-12}" text-anchor="end">{x1:g} s</text>',
           f'<text x="12" y="{(T+height-B)/2:.0f}" transform="rotate(-90 12 {(T+height-B)/2:.0f})" text-anchor="middle">{ylabel}</text>']
    for k, (label, colour, xs, ys) in enumerate(series):
        pts = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in zip(xs, ys))
        out.append(f'<polyline fill="none" stroke="{colour}" stroke-width="1.3" points="{pts}"/>')
        out.append(f'<text x="{L+8}" y="{T+14+14*k}" fill="{colour}">{label}</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quadtune", required=True)
    ap.add_argument("--job", required=True)
    ap.add_argument("--run", required=True, help="the tuning run's folder (best.json, validation.json)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--held-out", type=int, default=0, help="held-out runs to score (default: the run's validation runs)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--wall", default="", help="the tuning's wall time, as measured, for the page")
    a = ap.parse_args()
    q = os.path.abspath(a.quadtune)
    best = os.path.join(a.run, "best.json")
    os.makedirs(a.out, exist_ok=True)
    b = json.load(open(best))
    validation = json.load(open(os.path.join(a.run, "validation.json")))
    runs = a.held_out or int(validation["runs"])

    sets = [("PX4 x500 defaults", None, "#1f77b4"), ("tuned", best, "#d62728")]
    nominal = {}
    for name, gains, _ in sets:
        for t in TASKS:
            csv_path = os.path.join(a.out, f"{t}-{'tuned' if gains else 'default'}.csv") if t == "px4-step" else None
            nominal[(name, t)] = simulate(q, gains, t, csv_path)

    def one(args):
        gains, i = args
        return held_out(q, a.job, gains, i, runs)

    held = {}
    with ThreadPoolExecutor(max_workers=a.jobs) as ex:
        for name, gains, _ in sets:
            held[name] = list(ex.map(one, [(gains, i) for i in range(1, runs + 1)]))

    lines = []
    lines.append("# PX4 on the x500: PX4's defaults and the robustly tuned set\n")
    lines.append(f"Made by `python3 scripts/px4_evidence.py --quadtune QUADTUNE --job {a.job} --run RUN --out {a.out}` "
                 f"from the run of `quadtune tune {a.job}` ({b.get('software', '')}, seed {b.get('seed')}, "
                 f"{b.get('algorithm')}, {b.get('evaluations')} evaluations). Every figure is a `quadtune simulate` run: "
                 "the nominal x500 per task, and the job's held-out draws (`simulate --job --validation-run I`).\n")
    if a.wall:
        lines.append(f"The tuning, validation included, took {a.wall}.\n")
    # The run's own files and the exported parameter files, beside this page.
    run_copy = os.path.join(a.out, "run")
    os.makedirs(run_copy, exist_ok=True)
    for name in ("best.json", "summary.json", "history.csv", "validation.json", "job.toml", "tune.log"):
        src = os.path.join(a.run, name)
        if os.path.exists(src):
            with open(src, "rb") as f_in, open(os.path.join(run_copy, name), "wb") as f_out:
                f_out.write(f_in.read())
    params = os.path.join(a.out, "x500-tuned.params")
    run([q, "export", best, "--format", "px4-params", "--out", params])
    lines.append("Files: the run's [best.json](run/best.json), [summary.json](run/summary.json), "
                 "[history.csv](run/history.csv), [validation.json](run/validation.json), "
                 "[job.toml](run/job.toml), [tune.log](run/tune.log); the QGroundControl files "
                 "[x500-tuned.params](x500-tuned.params) and its rollback "
                 "[x500-tuned.rollback.params](x500-tuned.rollback.params) "
                 f"(`quadtune export RUN/best.json --format px4-params --out x500-tuned.params`). "
                 "The objectives tried before this one: [variants.md](variants.md).\n")
    lines.append("## The four tasks on the nominal x500\n")
    lines.append("| task | set | L | pos_rms m | pos_max m | att_rms deg | J_track | P_wrench_rms W | P_copper_mean W | t_settle_5cm s | alloc sat. |")
    lines.append("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    better = []
    for t in TASKS:
        for name, _, _ in sets:
            m = nominal[(name, t)]
            lines.append(f"| {t} | {name} | {m['L']:.5f} | {m['pos_rms']:.5f} | {m['pos_max']:.4f} | {m['att_rms_deg']:.4f} | "
                         f"{m['J_track']:.5f} | {m['P_wrench_rms']:.4f} | {m['P_copper_mean']:.4f} | {m['t_settle_5cm']:.3f} | "
                         f"{m['alloc_saturated_frac']:.3f} |")
        d, tu = nominal[(sets[0][0], t)], nominal[(sets[1][0], t)]
        better.append((t, "nominal", tu["L"] < d["L"], tu["pos_rms"] < d["pos_rms"], d, tu))
    lines.append("")
    lines.append(f"## Over the {runs} held-out draws (median per task)\n")
    lines.append("| task | runs | median L default | median L tuned | median pos_rms default m | median pos_rms tuned m | diverged default | diverged tuned |")
    lines.append("|---|---:|---:|---:|---:|---:|---:|---:|")
    for t in TASKS:
        dl = [r for r in held[sets[0][0]] if r["task"] == t]
        tl = [r for r in held[sets[1][0]] if r["task"] == t]
        md = (statistics.median(r["L"] for r in dl), statistics.median(r["pos_rms"] for r in dl))
        mt = (statistics.median(r["L"] for r in tl), statistics.median(r["pos_rms"] for r in tl))
        lines.append(f"| {t} | {len(dl)} | {md[0]:.5f} | {mt[0]:.5f} | {md[1]:.5f} | {mt[1]:.5f} | "
                     f"{sum(r['diverged'] for r in dl)} | {sum(r['diverged'] for r in tl)} |")
        better.append((t, "held-out median", mt[0] < md[0], mt[1] < md[1], None, None))
    lines.append("")
    lines.append("## Targets\n")
    lines.append("| task | on | tuned L lower | tuned pos_rms lower |")
    lines.append("|---|---|---|---|")
    for t, on, l_ok, p_ok, _, _ in better:
        lines.append(f"| {t} | {on} | {'yes' if l_ok else '**no**'} | {'yes' if p_ok else '**no**'} |")
    lines.append("")
    v = validation
    lines.append("## Validation (the run's own, `validation.json`)\n")
    lines.append(f"- tuned: {v.get('failures')} "
                 f"of {v.get('runs')} held-out runs failed; one-sided 95 % upper bound on the failure probability "
                 f"{100 * v.get('failure_upper_95', float('nan')):.3f} %; median L {v.get('median_L')}, worst L {v.get('worst_L')}.")
    base = v.get("base") or {}
    if base:
        lines.append(f"- base (PX4 x500 defaults): {base.get('failures')} "
                     f"of {base.get('runs')} failed, bound {100 * base.get('failure_upper_95', float('nan')):.3f} %, median L {base.get('median_L')}.")
    lines.append(f"- limits: {json.dumps(v.get('limits'))}\n")
    lines.append("## The parameters (`quadtune export RUN/best.json --format px4-params`)\n")
    lines.append("| parameter | PX4 x500 default | tuned | change |")
    lines.append("|---|---:|---:|---:|")
    for n in sorted(b["free"]):
        d = b["base_values"][n]
        t = b["gains"][n]
        ch = f"{100 * (t - d) / d:+.1f} %" if d else "–"
        lines.append(f"| `{n}` | {d:.6g} | {t:.6g} | {ch} |")
    lines.append("")
    # Step response plots.
    dflt = read_csv(os.path.join(a.out, "px4-step-default.csv"))
    tune = read_csv(os.path.join(a.out, "px4-step-tuned.csv"))
    plots = [("x", "x [m]", "position north"), ("pitch_deg", "pitch [deg]", "attitude"),
             ("q", "q [rad/s]", "pitch rate"), ("wcmd1", "rad/s", "motor 1 speed command")]
    lines.append("## px4-step: PX4's defaults (blue) and the tuned set (red)\n")
    for col, ylabel, title in plots:
        path = os.path.join(a.out, f"step-{col}.svg")
        svg_plot(f"px4-step: {title}", ylabel,
                 [("default", "#1f77b4", dflt["t"], dflt[col]), ("tuned", "#d62728", tune["t"], tune[col])], path)
        lines.append(f"![{title}](step-{col}.svg)\n")
    for name in ("px4-step-default.csv", "px4-step-tuned.csv"):
        os.remove(os.path.join(a.out, name))
    with open(os.path.join(a.out, "README.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    json.dump({"nominal": {f"{k[0]}|{k[1]}": v for k, v in nominal.items()}}, open(os.path.join(a.out, "nominal.json"), "w"), indent=1)
    print(f"wrote {a.out}/README.md")


if __name__ == "__main__":
    main()
