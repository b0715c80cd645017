#!/usr/bin/env python3
"""Sums a Chrome trace written by LibTorch's profiler (bench_train_step with BENCH_TRACE) per op.

  python3 bench/trace_summary.py TRACE.json [top=25] [scope]

scope: only the ops inside that user scope (the bench marks "world_model" and "actor_critic").

Prints, per op name, the number of calls, the self time (the op's own time, its nested ops
removed) and the total time, largest self time first, and the share of the traced wall time.
Backward ops appear under their autograd names (e.g. NativeLayerNormBackward0).
"""
import collections
import json
import sys


def load_events(path):
    with open(path) as f:
        text = f.read().strip()
    # The legacy profiler may leave a trailing comma before the closing bracket.
    if text.endswith(",]"):
        text = text[:-2] + "]"
    data = json.loads(text)
    events = data["traceEvents"] if isinstance(data, dict) else data
    return [e for e in events if e.get("ph") == "X"]


def self_times(events):
    calls = collections.Counter()
    total = collections.Counter()
    own = collections.Counter()
    by_thread = collections.defaultdict(list)
    for e in events:
        by_thread[e.get("tid", 0)].append(e)
    for evs in by_thread.values():
        evs.sort(key=lambda e: (e["ts"], -e["dur"]))
        stack = []  # (end, name)
        for e in evs:
            start, dur, name = e["ts"], e["dur"], e["name"]
            while stack and stack[-1][0] <= start:
                stack.pop()
            if stack:
                own[stack[-1][1]] -= dur
            else:
                total["<top>"] += dur
            calls[name] += 1
            total[name] += dur
            own[name] += dur
            stack.append((start + dur, name))
    return calls, own, total


def main():
    path = sys.argv[1]
    top = int(sys.argv[2]) if len(sys.argv) > 2 else 25
    events = load_events(path)
    if len(sys.argv) > 3:
        scopes = [e for e in events if e["name"] == sys.argv[3]]
        if not scopes:
            sys.exit(f"no scope named {sys.argv[3]} in {path}")
        inside = lambda e: any(s["ts"] <= e["ts"] and e["ts"] + e["dur"] <= s["ts"] + s["dur"] for s in scopes)
        events = [e for e in events if inside(e) and e["name"] != sys.argv[3]]
    calls, own, total = self_times(events)
    wall = max(e["ts"] + e["dur"] for e in events) - min(e["ts"] for e in events)
    print(f"traced wall time {wall / 1e3:.1f} ms, top-level op time {total['<top>'] / 1e3:.1f} ms")
    print(f"{'op':44s} {'calls':>7s} {'self ms':>9s} {'share':>6s} {'total ms':>9s}")
    for name, t in sorted(own.items(), key=lambda kv: -kv[1])[:top]:
        print(f"{name[:44]:44s} {calls[name]:7d} {t / 1e3:9.1f} {100 * t / wall:5.1f}% {total[name] / 1e3:9.1f}")


if __name__ == "__main__":
    main()
