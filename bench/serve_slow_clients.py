#!/usr/bin/env python3
"""How `quadtune serve` answers while slow clients hold connections open.

usage: bench/serve_slow_clients.py QUADTUNE [--slow 100] [--clients 40] [--requests 400]
                                   [--wait 15] [--probe-for 2] [--json]

Starts `QUADTUNE serve --port 0 --rate 0` on a fresh state directory with three queued jobs
(loopback only), opens --slow connections that each send half a request line and then wait,
then runs --clients threads making --requests requests in all (GET /api/info and
/api/jobs?limit=5 in turn, one connection each), and meanwhile a probe that asks for /api/info
every 250 ms on a fresh connection, for at least --probe-for seconds. Reports the probe's latencies, the
clients' answers (status counts, latency percentiles, refused = closed without an answer) and
when the server closed the slow connections. Every socket has a timeout of --wait seconds, so
a server that never answers is reported as such rather than hanging the script. Results go to
bench/results/serve-slow-clients.md.
"""
import argparse
import json
import os
import re
import select
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time

HALF_REQUEST_LINE = b"GET /api/in"


def request(port, wait, path="/api/info"):
    """(status or None, seconds, error text) of one GET on a fresh connection."""
    t0 = time.monotonic()
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=wait) as s:
            s.settimeout(wait)
            s.sendall(f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n".encode())
            data = b""
            while True:
                chunk = s.recv(65536)
                if not chunk:
                    break
                data += chunk
        m = re.match(rb"HTTP/1\.[01] (\d{3})", data)
        if not m:
            return None, time.monotonic() - t0, "closed without an answer"
        return int(m.group(1)), time.monotonic() - t0, ""
    except socket.timeout:
        return None, time.monotonic() - t0, "timeout"
    except OSError as e:
        return None, time.monotonic() - t0, type(e).__name__


def make_store(binary, state):
    """Three queued jobs, so that /api/jobs reads a real store."""
    job = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "jobs",
                       "quick-pc-p2p.toml")
    for _ in range(3):
        subprocess.run([binary, "submit", job, "--state", state], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def start_server(binary, state):
    proc = subprocess.Popen([binary, "serve", "--state", state, "--port", "0", "--rate", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    line = proc.stdout.readline()
    m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
    if not m:
        proc.kill()
        sys.exit(f"quadtune serve did not print its address (got {line!r})")
    return proc, int(m.group(1))


def pct(xs, p):
    if not xs:
        return None
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(p / 100 * (len(xs) - 1))))]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binary")
    ap.add_argument("--slow", type=int, default=100)
    ap.add_argument("--clients", type=int, default=40)
    ap.add_argument("--requests", type=int, default=400)
    ap.add_argument("--wait", type=float, default=15.0)
    ap.add_argument("--probe-for", type=float, default=2.0)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()

    state = tempfile.mkdtemp(prefix="serve-slow-")
    make_store(a.binary, state)
    proc, port = start_server(a.binary, state)
    out = {"binary": a.binary, "slow": a.slow, "clients": a.clients, "requests": a.requests}
    try:
        # A baseline answer before any load.
        status, dt, err = request(port, a.wait)
        out["idle_info"] = {"status": status, "s": round(dt, 4), "error": err}

        slow = []
        opened_at = time.monotonic()
        for _ in range(a.slow):
            s = socket.create_connection(("127.0.0.1", port), timeout=a.wait)
            s.sendall(HALF_REQUEST_LINE)
            slow.append(s)
        out["slow_open_s"] = round(time.monotonic() - opened_at, 3)

        closed = {}  # fileno -> seconds after opened_at

        def watch_slow():
            end = opened_at + a.wait + 5
            live = {s.fileno(): s for s in slow}
            while live and time.monotonic() < end:
                r, _, _ = select.select(list(live.values()), [], [], 0.05)
                for s in r:
                    try:
                        data = s.recv(4096)
                    except OSError:
                        data = b""
                    if not data:  # EOF or reset: the server let it go
                        closed[s.fileno()] = time.monotonic() - opened_at
                        del live[s.fileno()]

        watcher = threading.Thread(target=watch_slow)
        watcher.start()

        results = []
        lock = threading.Lock()
        per_client = [a.requests // a.clients + (1 if i < a.requests % a.clients else 0)
                      for i in range(a.clients)]

        deadline = time.monotonic() + 2 * a.wait  # a stalled server must not stall the script

        def client(n):
            for i in range(n):
                if time.monotonic() > deadline:
                    with lock:
                        results.append((None, 0.0, "not sent (deadline)"))
                    continue
                r = request(port, a.wait, "/api/jobs?limit=5" if i % 2 else "/api/info")
                with lock:
                    results.append(r)

        probes = []
        done = threading.Event()

        def probe():
            # At least --probe-for seconds, so that some probes fall while the slow
            # connections are still open, however quickly the clients finish.
            while not done.is_set() or time.monotonic() - opened_at < a.probe_for:
                t_start = time.monotonic() - opened_at
                status, dt, err = request(port, a.wait)
                probes.append({"at_s": round(t_start, 3), "status": status, "s": round(dt, 4),
                               "error": err})
                time.sleep(0.25)

        threads = [threading.Thread(target=client, args=(n,)) for n in per_client]
        prober = threading.Thread(target=probe)
        t0 = time.monotonic()
        prober.start()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        load_s = time.monotonic() - t0
        done.set()
        prober.join()
        watcher.join()
        for s in slow:
            s.close()

        ok = [dt for st, dt, _ in results if st is not None]
        statuses = {}
        for st, _, err in results:
            key = str(st) if st is not None else err
            statuses[key] = statuses.get(key, 0) + 1
        out["load_wall_s"] = round(load_s, 3)
        out["client_answers"] = statuses
        out["client_latency_s"] = {"p50": pct(ok, 50), "p99": pct(ok, 99), "max": max(ok) if ok else None}
        out["probes"] = probes
        answered = [p["s"] for p in probes if p["status"] == 200]
        out["probe_max_s"] = max((p["s"] for p in probes), default=None)
        out["probe_all_200_within_1s"] = bool(probes) and all(
            p["status"] == 200 and p["s"] <= 1.0 for p in probes)
        out["probe_median_s"] = statistics.median(answered) if answered else None
        times = sorted(closed.values())
        out["slow_closed"] = len(times)
        out["slow_closed_by_s"] = {"first": times[0] if times else None,
                                   "median": pct(times, 50), "last": times[-1] if times else None}
        status_line = open(f"/proc/{proc.pid}/status").read()
        out["server_threads"] = int(re.search(r"Threads:\s+(\d+)", status_line).group(1))
        out["server_rss_kib"] = int(re.search(r"VmRSS:\s+(\d+)", status_line).group(1))
        status, dt, err = request(port, a.wait)
        out["info_after"] = {"status": status, "s": round(dt, 4), "error": err}
        if status == 200:
            with socket.create_connection(("127.0.0.1", port), timeout=a.wait) as s:
                s.sendall(b"GET /api/info HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n")
                body = b""
                while True:
                    c = s.recv(65536)
                    if not c:
                        break
                    body += c
            try:
                out["info_body"] = json.loads(body.split(b"\r\n\r\n", 1)[1])
            except (ValueError, IndexError):
                pass
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
        shutil.rmtree(state, ignore_errors=True)

    if a.json:
        print(json.dumps(out, indent=1))
        return
    print(f"{a.binary}: {a.slow} slow connections, {a.clients} clients x {a.requests} requests")
    print(f"  idle /api/info: {out['idle_info']}")
    print(f"  clients: {out['client_answers']} in {out['load_wall_s']} s; latency {out['client_latency_s']}")
    print(f"  probes: {len(out['probes'])}, max {out['probe_max_s']} s, median answered {out['probe_median_s']} s, "
          f"all 200 within 1 s: {out['probe_all_200_within_1s']}")
    for p in out["probes"][:8]:
        print(f"    at {p['at_s']} s: {p['status']} in {p['s']} s {p['error']}")
    print(f"  slow connections closed by the server: {out['slow_closed']} of {a.slow}, "
          f"times {out['slow_closed_by_s']}")
    print(f"  server: {out['server_threads']} threads, {out['server_rss_kib']} KiB resident")
    print(f"  /api/info after: {out['info_after']}")
    if "info_body" in out:
        print(f"  {json.dumps(out['info_body'])}")


if __name__ == "__main__":
    main()
