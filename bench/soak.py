#!/usr/bin/python3
"""Soak test of probelessd (a bench job, not CI): replays a recording in a loop
at max rate to N watching clients for a while and samples the daemon's memory
(VmRSS), open descriptors and the published latency, then reports the RSS
slope (least squares, MB/h, with its standard error), the descriptor counts,
and latency and processing time p50/p99 over the first and the last tenth of
the run, with every sample. At max rate the source fills the frame queue, so
the latency (receive to publish) is mostly the wait in that queue and scales
with the machine's load; the processing time is the pipeline's own.

  bench/soak.py --probelessd build/src/service/probelessd --recording DIR \
      --minutes 30 --watchers 50 [--json out.json]
"""
import argparse, json, os, socket, statistics, subprocess, sys, tempfile, threading, time


def watcher(path, stop, latencies, lock):
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.connect(path)
    s.sendall(b'{"cmd":"watch"}\n')
    buf = b""
    while not stop.is_set():
        chunk = s.recv(65536)
        if not chunk:
            break
        buf += chunk
        *lines, buf = buf.split(b"\n")
        for line in lines:
            if b'"ILLUM"' in line:
                msg = json.loads(line)
                if msg.get("latency_ms") is not None:
                    with lock:
                        latencies.append((time.monotonic(), msg["latency_ms"], msg.get("processing_ms")))
    s.close()


def rss_kb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def percentile(values, q):
    if not values:
        return float("nan")
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))]


def fit_slope(xs, ys):
    """Least-squares slope of ys over xs and its standard error (residual
    variance over the spread of xs), so a slope can be told from noise."""
    n = len(xs)
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    sxx = max(1e-12, sum((x - mx) ** 2 for x in xs))
    slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    resid = sum((y - my - slope * (x - mx)) ** 2 for x, y in zip(xs, ys))
    se = (resid / max(1, n - 2) / sxx) ** 0.5
    return slope, se


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--probelessd", required=True)
    ap.add_argument("--recording", required=True)
    ap.add_argument("--minutes", type=float, default=30)
    ap.add_argument("--watchers", type=int, default=50)
    ap.add_argument("--sample-s", type=float, default=10)
    ap.add_argument("--json")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp()
    sock = os.path.join(tmp, "soak.sock")
    daemon = subprocess.Popen([a.probelessd, "--replay", a.recording, "--loop", "--max-rate", "--socket", sock,
                               "--log-level", "warning"], stderr=open(os.path.join(tmp, "daemon.log"), "w"))
    for _ in range(200):
        if os.path.exists(sock):
            break
        time.sleep(0.05)
    stop, lock, latencies = threading.Event(), threading.Lock(), []
    threads = [threading.Thread(target=watcher, args=(sock, stop, latencies, lock), daemon=True)
               for _ in range(a.watchers)]
    for t in threads:
        t.start()
    t0 = time.monotonic()
    samples = []  # (s since start, rss MB, fds)
    while time.monotonic() - t0 < a.minutes * 60:
        if daemon.poll() is not None:
            print(f"probelessd exited with {daemon.returncode}", file=sys.stderr)
            return 1
        samples.append((time.monotonic() - t0, rss_kb(daemon.pid) / 1024.0, len(os.listdir(f"/proc/{daemon.pid}/fd"))))
        time.sleep(a.sample_s)
    stop.set()
    daemon.terminate()
    code = daemon.wait(timeout=10)
    # The RSS slope after the first tenth (allocator and caches warm up).
    warm = [s for s in samples if s[0] >= 0.1 * a.minutes * 60] or samples
    slope, slope_se = fit_slope([s[0] / 3600.0 for s in warm], [s[1] for s in warm])
    # A leak grows in both halves; warm-up ends well within the first.
    late = [s for s in samples if s[0] >= 0.5 * a.minutes * 60] or samples
    slope_late, slope_late_se = fit_slope([s[0] / 3600.0 for s in late], [s[1] for s in late])
    span = a.minutes * 60
    first = [l for t, l, _ in latencies if t - t0 < 0.1 * span]
    last = [l for t, l, _ in latencies if t - t0 > 0.9 * span]
    first_proc = [p for t, _, p in latencies if t - t0 < 0.1 * span and p is not None]
    last_proc = [p for t, _, p in latencies if t - t0 > 0.9 * span and p is not None]
    report = {
        "minutes": a.minutes, "watchers": a.watchers, "reports_received": len(latencies),
        "rss_mb_start": samples[0][1], "rss_mb_end": samples[-1][1], "rss_mb_max": max(s[1] for s in samples),
        "rss_slope_mb_per_h": slope, "rss_slope_stderr_mb_per_h": slope_se,
        "rss_slope_second_half_mb_per_h": slope_late, "rss_slope_second_half_stderr_mb_per_h": slope_late_se,
        "fds_start": samples[0][2], "fds_end": samples[-1][2], "fds_min": min(s[2] for s in samples),
        "fds_max": max(s[2] for s in samples),
        "latency_ms_first_tenth": {"p50": percentile(first, 0.5), "p99": percentile(first, 0.99)},
        "latency_ms_last_tenth": {"p50": percentile(last, 0.5), "p99": percentile(last, 0.99)},
        "processing_ms_first_tenth": {"p50": percentile(first_proc, 0.5), "p99": percentile(first_proc, 0.99)},
        "processing_ms_last_tenth": {"p50": percentile(last_proc, 0.5), "p99": percentile(last_proc, 0.99)},
        "loadavg_1min_end": os.getloadavg()[0],
        "samples_s_rss_mb_fds": samples,
        "exit_code_after_sigterm": code,
    }
    print(json.dumps(report, indent=2))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(report, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
