#!/usr/bin/env python3
"""Scaling model of `mpirun -np P phri tune`: a discrete-event simulation of phri's scheduler.

Input: the timing trace of a real run (PHRI_TIMING_TRACE=FILE phri tune ...; docs/performance.md,
"Scaling over ranks"): every bank evaluation (its runs, start, end, bytes gathered) and every run
(its wall time and simulated time). The trace's sequence is replayed on P ranks x T threads:

- the search's own work between two evaluations (NLopt, the cost, the checkpoint) is taken
  from the trace and stays sequential: every rank does it;
- within an evaluation, rank 0's threads take the next run index from the queue at no cost; a
  thread of another rank asks rank 0 (one request in flight per rank, answered by rank 0's
  service thread, which polls every 0.2 ms while idle and answers queued requests one after
  the other) and pays a round trip;
- when every run is done, the results are gathered on every rank (MPI_Allgatherv of the bytes
  the trace measured): latency x ceil(log2 P) + bytes / bandwidth;
- (b) K candidates per round: K consecutive evaluations of the trace go as one batch of K x N
  runs (as a local stage with `starts: K` or a DE stage with `population: K` does), their
  sequential parts still one after the other. A trace of such a run (bench/scaling_starts.yaml,
  bench/scaling_population.yaml) already has its rounds as batches: model it as traced.

For each curve the model prints how many ranks are useful: the fewest of the ranks modelled
that reach 90 % of the curve's highest speed-up (more ranks than that add less than a tenth),
and the largest round's runs (the most ranks a round can keep busy at all).

Each worker is assumed to have a core of its own. Usage:

  bench/scaling_model.py TRACE [--measured LABEL=SECONDS ...] [--png docs/scaling.png]

prints the fit of wall time against simulated time, the bank sizes and message sizes, the
predicted makespans for 1..1024 ranks and writes the speed-up and efficiency plot.
"""
import argparse
import heapq
import json
import math
import random

import numpy as np


def load(path, clock):
    """The trace's evaluations, with their run times and the sequential part before each.

    clock "cpu": each run's thread CPU time and the process's CPU time between evaluations (what
    they cost on cores of their own: the prediction for an idle machine; needs a 1-thread
    trace); "wall": the wall times as measured (on a loaded machine, inflated by the load)."""
    with open(path) as f:
        t = json.load(f)
    runs = {}
    for row in t["runs"]:
        e, index, worker, start, wall, cpu, sim = row
        runs.setdefault(e, []).append((index, cpu if clock == "cpu" else wall, sim))
    out = []
    previous_end = 0.0
    previous_cpu = 0.0
    for e, n, start, end, nbytes, cpu_end in t["evaluations"]:
        rs = sorted(runs.get(e, []))
        times = [w for _, w, _ in rs]
        sims = [s for _, _, s in rs]
        if clock == "cpu":
            # The process's CPU time since the last evaluation, less this one's runs.
            gap = max(0.0, cpu_end - previous_cpu - sum(times))
        else:
            gap = start - previous_end
        out.append({"n": n, "gap": gap, "span": end - start, "walls": times, "sims": sims,
                    "bytes": nbytes})
        previous_end = end
        previous_cpu = cpu_end
    total = t["total_cpu_s"] if clock == "cpu" else t["total_s"]
    tail = total - (previous_cpu if clock == "cpu" else previous_end)
    t["total"] = total
    return t, out, max(0.0, tail)


def evaluation_span(walls, ranks, threads, params, rng):
    """Makespan of one batch of runs (index order) on ranks x threads, gather included."""
    n = len(walls)
    rtt = params["rtt"]
    poll = params["poll"]
    # Events: (time, worker id); workers 0..threads-1 are rank 0's.
    workers = [(0.0, w) for w in range(ranks * threads)]
    heapq.heapify(workers)
    rank_free = [0.0] * ranks  # one request in flight per rank
    server_free = 0.0
    next_index = 0
    finish = 0.0
    while workers:
        t, w = heapq.heappop(workers)
        rank = w // threads
        if rank == 0:
            got = t
        else:
            ask = max(t, rank_free[rank])
            arrive = ask + rtt / 2
            if arrive >= server_free:  # the service thread is asleep between two polls
                served = arrive + rng.uniform(0.0, poll)
            else:  # queued behind other requests: answered right after them
                served = server_free
            served += params["service"]
            server_free = served
            got = served + rtt / 2
            rank_free[rank] = got
        if next_index >= n:
            finish = max(finish, got)
            continue
        i = next_index
        next_index += 1
        heapq.heappush(workers, (got + walls[i], w))
    return finish


def gather_time(nbytes, ranks, params):
    if ranks == 1:
        return 0.0
    return params["latency"] * math.ceil(math.log2(ranks)) + nbytes * (ranks - 1) / ranks / \
        params["bandwidth"]


def makespan(evals, tail, ranks, threads, k, params, seed=1):
    rng = random.Random(seed)
    total = tail
    for r in range(0, len(evals), k):
        group = evals[r:r + k]
        walls = [w for e in group for w in e["walls"]]
        nbytes = sum(e["bytes"] if e["bytes"] else 80 * e["n"] for e in group)
        total += sum(e["gap"] for e in group)
        total += evaluation_span(walls, ranks, threads, params, rng)
        total += gather_time(nbytes, ranks, params)
    return total


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("trace")
    p.add_argument("--threads", type=int, default=1, help="threads per rank in the model")
    p.add_argument("--clock", choices=["cpu", "wall"], default="cpu",
                   help="run times: thread CPU time (idle cores) or wall time as measured")
    p.add_argument("--starts", type=int, nargs="*", default=[4, 16], help="K of mode (b)")
    p.add_argument("--rtt", type=float, default=50e-6, help="request round trip [s]")
    p.add_argument("--service", type=float, default=5e-6,
                   help="rank 0's time to answer one request [s]")
    p.add_argument("--latency", type=float, default=20e-6, help="collective latency per step [s]")
    p.add_argument("--bandwidth", type=float, default=1e9, help="gather bandwidth [B/s]")
    p.add_argument("--measured", nargs="*", default=[],
                   help="RANKSxTHREADS=SECONDS measured wall times of the same command")
    p.add_argument("--png", help="write the speed-up / efficiency plot here")
    p.add_argument("--by-round-size", action="store_true",
                   help="also model the rounds of each size alone (e.g. a DE stage's "
                        "generations apart from a one-candidate local stage)")
    p.add_argument("--first-label", default="(a) one candidate per round",
                   help="label of the rounds as traced")
    a = p.parse_args()
    params = {"rtt": a.rtt, "poll": 200e-6, "service": a.service, "latency": a.latency,
              "bandwidth": a.bandwidth}

    trace, evals, tail = load(a.trace, a.clock)
    walls = np.array([w for e in evals for w in e["walls"]])
    sims = np.array([s for e in evals for s in e["sims"]])
    sizes = sorted({e["n"] for e in evals})
    gaps = np.array([e["gap"] for e in evals])
    spans = np.array([e["span"] for e in evals])
    print(f"trace: {a.trace}: {len(evals)} bank evaluations, {walls.size} runs, "
          f"{trace['total_s']:.2f} s wall, {trace['total_cpu_s']:.2f} s CPU "
          f"({trace['ranks']} rank(s) x {trace['threads']} thread(s)); model clock: {a.clock}")
    print(f"bank sizes (runs per evaluation): {sizes}")
    ok = sims > 0
    if ok.sum() >= 2:
        b, c = np.polyfit(sims[ok], walls[ok], 1)
        print(f"run {a.clock} time vs simulated time: {c * 1e3:.2f} ms + {b * 1e3:.3f} ms per "
              f"simulated s (simulated {sims[ok].min():.1f}-{sims[ok].max():.1f} s, wall "
              f"{walls.min() * 1e3:.1f}-{walls.max() * 1e3:.1f} ms, median "
              f"{np.median(walls) * 1e3:.1f} ms, longest / mean {walls.max() / walls.mean():.2f})")
    per_run = [e["bytes"] / e["n"] for e in evals if e["bytes"]]
    msg = f"{np.mean(per_run):.0f} B per run (measured)" if per_run else "~80 B per run (assumed)"
    print(f"messages: a request and a reply of 4 and 8 B per run; the gather {msg}")
    runs_total = sum(sum(e["walls"]) for e in evals)
    print(f"sequential part: {gaps.sum() + tail:.2f} s of {trace['total']:.2f} s "
          f"({100 * (gaps.sum() + tail) / trace['total']:.1f} %), runs {runs_total:.2f} s")

    ranks = [1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024]
    modes = [(a.first_label, 1)] + [
        (f"(b) {k} candidates per round", k) for k in a.starts]
    curves = {}
    base = makespan(evals, tail, 1, a.threads, 1, params)
    print(f"\nmodel: {a.threads} thread(s) per rank, request {a.rtt * 1e6:.0f} us, "
          f"latency {a.latency * 1e6:.0f} us, {a.bandwidth / 1e9:.1f} GB/s")
    print("ranks " + " ".join(f"{r:>8d}" for r in ranks))
    for label, k in modes:
        t = [makespan(evals, tail, r, a.threads, k, params) for r in ranks]
        curves[label] = np.array(t)
        print(f"{label}\n  s   " + " ".join(f"{x:8.2f}" for x in t))
        print("  S   " + " ".join(f"{base / x:8.2f}" for x in t))
        speedups = base / np.array(t)
        useful = next(r for r, x in zip(ranks, speedups) if x >= 0.9 * speedups.max())
        largest = max(sum(e["n"] for e in evals[i:i + k]) for i in range(0, len(evals), k))
        print(f"  useful ranks: {useful} (90 % of the highest speed-up, {speedups.max():.1f}); "
              f"largest round {largest} runs")
    seq = gaps.sum() + tail
    print(f"Amdahl bound (sequential part alone): speed-up <= {base / seq:.1f}")
    if a.by_round_size:
        for n in sorted({e["n"] for e in evals}, reverse=True):
            group = [e for e in evals if e["n"] == n]
            t = np.array([makespan(group, 0.0, r, a.threads, 1, params) for r in ranks])
            speedups = t[0] / t
            useful = next(r for r, x in zip(ranks, speedups) if x >= 0.9 * speedups.max())
            print(f"rounds of {n} runs alone ({len(group)} rounds, {t[0]:.2f} s of the "
                  f"{base:.2f} s on 1 rank)\n  s   " + " ".join(f"{x:8.2f}" for x in t))
            print("  S   " + " ".join(f"{x:8.2f}" for x in speedups))
            print(f"  useful ranks: {useful} (90 % of the highest speed-up, "
                  f"{speedups.max():.1f})")

    measured = []
    for m in a.measured:
        shape, seconds = m.split("=")
        r, th = (int(x) for x in shape.split("x"))
        predicted = makespan(evals, tail, r, th, 1, params)
        measured.append((r, th, float(seconds), predicted))
        print(f"measured {r} rank(s) x {th} thread(s): {float(seconds):.2f} s, "
              f"model {predicted:.2f} s")

    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
        for label, t in curves.items():
            ax1.loglog(ranks, base / t, marker="o", ms=3, label=label)
            ax2.semilogx(ranks, base / t / np.array(ranks), marker="o", ms=3, label=label)
        ax1.loglog(ranks, ranks, "k:", lw=0.8, label="ideal")
        # Measured speed-ups are relative to the measured 1 x 1 time (same machine, same load).
        one = [s for r, th, s, _ in measured if r * th == 1]
        for r, th, s, _ in measured:
            if one:
                marker = "k^" if th == 1 else "kv"
                ax1.plot([r * th], [one[0] / s], marker, ms=6)
                ax2.plot([r * th], [one[0] / s / (r * th)], marker, ms=6)
        if one:
            ax1.plot([], [], "k^", label="measured here: ranks x 1 thread")
            ax1.plot([], [], "kv", label="measured here: 1 rank x threads")
        ax1.set_xlabel("ranks (1 thread each)")
        ax1.set_ylabel("speed-up over 1 rank")
        ax2.set_xlabel("ranks (1 thread each)")
        ax2.set_ylabel("efficiency")
        ax2.set_ylim(0, 1.05)
        ax1.legend(fontsize=7)
        ax1.grid(True, which="both", lw=0.3)
        ax2.grid(True, which="both", lw=0.3)
        fig.suptitle(f"phri tune: {len(evals)} evaluations of {sizes} runs (model)", fontsize=9)
        fig.tight_layout()
        fig.savefig(a.png, dpi=110)
        print(f"plot: {a.png}")


if __name__ == "__main__":
    main()
