#!/usr/bin/python3
"""End-to-end figures of the browser view (issue 16) on a replay at 1x: slam_live --serve with N
protocol clients (Debian's python3-websockets), printing
  - voxel delta at the client after its map insertion (median, p95 ms)
  - pose update at the client after its frame was processed (median, p95 ms)
  - bandwidth per client after the snapshot (median and max over 1 s windows, Mbit/s)
  - SLAM frame latency (live_stats.json latency_median_ms) with N clients, and with none.
Usage: bench/view_live_bench.py BIN_DIR RUN_DIR [--clients 8] [--rate 1]"""
import argparse
import asyncio
import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'test', 'view'))
import view_client  # noqa: E402
import websockets  # noqa: E402


def free_port():
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def pct(values, q):
    v = sorted(values)
    return v[min(len(v) - 1, int(q * len(v)))] if v else float('nan')


async def counting_client(url, windows):
    """Counts bytes per 1 s window after the snapshot, without decoding (cheap)."""
    async with websockets.connect(url, max_size=None) as ws:
        snapshot_seen, start, n = False, None, 0
        while True:
            try:
                m = await ws.recv()
            except websockets.ConnectionClosed:
                break
            if not snapshot_seen:
                snapshot_seen = isinstance(m, bytes) and m[0] == 1
                continue
            now = time.time()
            if start is None:
                start = now
            while now - start >= 1.0:
                windows.append(n * 8 / 1e6)
                n, start = 0, start + 1.0
            n += len(m)
            if isinstance(m, str) and '"type":"end"' in m:
                break


async def clients(url, count):
    windows = [[] for _ in range(count)]
    tasks = [asyncio.ensure_future(view_client.collect(url, timeout_s=3600))]
    tasks += [asyncio.ensure_future(counting_client(url, windows[i])) for i in range(1, count)]
    results = await asyncio.gather(*tasks)
    return results[0], windows[1:]


def run_live(bin_dir, run, rate, n_clients):
    out = tempfile.mkdtemp(prefix='view-bench-')
    port = free_port()
    args = [bin_dir + '/slam_live', '--source', 'replay:' + run, '--rate', str(rate), '--out', out, '--no-status']
    if n_clients:
        args += ['--serve', '127.0.0.1:%d' % port, '--serve-linger', '2']
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    state, windows = None, []
    if n_clients:
        deadline = time.time() + 20
        while time.time() < deadline:
            try:
                socket.create_connection(('127.0.0.1', port), timeout=0.2).close()
                break
            except OSError:
                time.sleep(0.02)
        state, windows = asyncio.run(clients('ws://127.0.0.1:%d/ws' % port, n_clients))
    proc.wait()
    with open(out + '/live_stats.json') as f:
        stats = json.load(f)
    return stats, state, windows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('bin_dir')
    ap.add_argument('run')
    ap.add_argument('--clients', type=int, default=8)
    ap.add_argument('--rate', type=float, default=1.0)
    a = ap.parse_args()
    stats, state, windows = run_live(a.bin_dir, a.run, a.rate, a.clients)
    lag_d = [x * 1e3 for x in state.delta_lag_s]
    lag_p = [x * 1e3 for x in state.pose_lag_s]
    bw = [w for ws in windows for w in ws]
    print('run %s at %gx, %d clients' % (os.path.basename(a.run.rstrip('/')), a.rate, a.clients))
    print('voxel delta after insertion: median %.2f ms, p95 %.2f ms (%d deltas)' % (
        statistics.median(lag_d), pct(lag_d, 0.95), len(lag_d)))
    print('pose after its frame:        median %.2f ms, p95 %.2f ms (%d poses)' % (
        statistics.median(lag_p), pct(lag_p, 0.95), len(lag_p)))
    print('bandwidth per client after the snapshot: median %.3f Mbit/s, max %.3f Mbit/s (%d windows)' % (
        statistics.median(bw), max(bw), len(bw)))
    print('final voxels at the client: %d (end message: %d)' % (len(state.voxels), state.last['end']['voxels']))
    print('SLAM frame latency with %d clients: median %.2f ms, p95 %.2f ms, dropped %d' % (
        a.clients, stats['latency_median_ms'], stats['latency_p95_ms'], stats['dropped_frames']))
    base, _, _ = run_live(a.bin_dir, a.run, a.rate, 0)
    print('SLAM frame latency without the view: median %.2f ms, p95 %.2f ms, dropped %d' % (
        base['latency_median_ms'], base['latency_p95_ms'], base['dropped_frames']))
    print('ratio (with / without): %.3f' % (stats['latency_median_ms'] / base['latency_median_ms']))


if __name__ == '__main__':
    main()
