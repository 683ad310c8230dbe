#!/usr/bin/env python3
"""The views' recovery after each kill of scripts/fault_kill.sh.

usage: scripts/fault_views.py EVENTS VIEWS

EVENTS (written by fault_kill.sh), one tab-separated record a line:
  quiet  START END                                   a window without kills (Unix seconds)
  control START END                                  a longer one, scored as if killed every 4 s
  kill   K NODE T_KILL DELAY_S READY_S SEEN          SEEN: when the new ready line was in the log
VIEWS: `holo topic hz tracer/views --each`, a line per view set: its publish time (Unix seconds)
and the ring's seq (which counts every view set published, also those the recorder did not see).

For each kill: the reference rate is the views' rate over the REFERENCE_S seconds before the kill
(view sets per second: the rate of the moment, which other work on the machine moves by a factor
of two within a minute; the quiet windows' rates are printed for comparison); the readiness R is the earlier of SEEN and T_KILL + DELAY_S +
READY_S (the launcher reaps a death at once, so the second is when the new process was ready by
the launcher's own clock). recover_s is the first moment t >= R at which the view sets published
in (t - 1 s, t] reach 80 % of the reference (0 when they never fell below it); the kill passes when
that is within 2 s. stall_s is the longest gap between two view sets from the kill to R + 2 s.
Prints a line per kill (tab-separated), then a summary; exits 1 when a kill did not pass.
A control stretch is scored the same way at a pseudo-kill every 4 s, with the node ready
PSEUDO_READY_S after it (the usual kill -> ready of a 0.5 s respawn delay): the share of those that
fail is the criterion's false-failure rate on this exhibit and machine (not counted in the exit
status).
"""
import bisect
import statistics
import sys
from collections import defaultdict

FRACTION = 0.8
WITHIN_S = 2.0
REFERENCE_S = 1.5
PSEUDO_EVERY_S = 4.0
PSEUDO_READY_S = 0.55


def main(events_path, views_path):
    quiets, kills, controls = [], [], []
    with open(events_path) as f:
        for line in f:
            p = line.rstrip("\n").split("\t")
            if p[0] == "quiet":
                quiets.append((float(p[1]), float(p[2])))
            elif p[0] == "kill":
                kills.append(p[1:])
            elif p[0] == "control":
                controls.append((float(p[1]), float(p[2])))
    times, seqs = [], []
    with open(views_path) as f:
        for line in f:
            p = line.split()
            if len(p) >= 2:
                times.append(float(p[0]))
                seqs.append(int(p[1]))
    if not times or not (quiets or controls):
        print(f"fault_views: no view sets in {views_path} or no quiet window in {events_path}")
        return 1

    def seq_at(t):
        """The newest seq published at or before t (the first seq - 1 before the record)."""
        i = bisect.bisect_right(times, t)
        return seqs[i - 1] if i else seqs[0] - 1

    def published(a, b):
        return seq_at(b) - seq_at(a)

    rates = [(a, b, published(a, b) / (b - a)) for a, b in quiets]

    def reference(t):
        return published(t - REFERENCE_S, t) / REFERENCE_S

    def score(t_kill, r):
        """(reference rate, view sets in the second before r, recover_s or None, longest gap)."""
        ref = reference(t_kill)
        need = FRACTION * ref
        at_ready = published(r - 1.0, r)
        recover = None
        if at_ready >= need:
            recover = 0.0
        else:
            i = bisect.bisect_right(times, r)
            while i < len(times) and times[i] <= r + WITHIN_S:
                if published(times[i] - 1.0, times[i]) >= need:
                    recover = times[i] - r
                    break
                i += 1
        j0 = bisect.bisect_left(times, t_kill)
        j1 = bisect.bisect_right(times, r + WITHIN_S)
        span = [t_kill] + times[j0:j1] + [r + WITHIN_S]
        return ref, at_ready, recover, max(b - a for a, b in zip(span, span[1:]))

    print("kill\tnode\treference_per_s\tlast_second_at_ready\trecover_s\tstall_s\tpass")
    failures, recovers, stalls = [], [], []
    by_type = defaultdict(lambda: [0, 0])
    for k, node, t_kill, delay, ready, seen in kills:
        kind = node.rstrip("0123456789")
        by_type[kind][0] += 1
        if seen == "-" or delay == "?" or ready == "?":
            failures.append(k)
            by_type[kind][1] += 1
            print(f"{k}\t{node}\t-\t-\tnot back\t-\tno")
            continue
        t_kill = float(t_kill)
        r = min(float(seen), t_kill + float(delay) + float(ready))
        ref, at_ready, recover, stall = score(t_kill, r)
        ok = recover is not None
        if ok:
            recovers.append(recover)
        else:
            failures.append(k)
            by_type[kind][1] += 1
        stalls.append(stall)
        rec = f"{recover:.3f}" if ok else f"> {WITHIN_S:.0f}"
        print(f"{k}\t{node}\t{ref:.2f}\t{at_ready}\t{rec}\t{stall:.3f}\t{'yes' if ok else 'no'}")

    pseudo = pseudo_failed = 0
    for a, b in controls:
        t = a + REFERENCE_S
        while t + PSEUDO_READY_S + WITHIN_S <= b:
            pseudo += 1
            if score(t, t + PSEUDO_READY_S)[2] is None:
                pseudo_failed += 1
            t += PSEUDO_EVERY_S
    if pseudo:
        print(f"control without kills ({sum(b - a for a, b in controls):.0f} s): {pseudo_failed} of "
              f"{pseudo} pseudo-kills every {PSEUDO_EVERY_S:.0f} s (ready {PSEUDO_READY_S} s after) "
              f"fail the same criterion")
    qr = [r for _, _, r in rates]
    if qr:
        print(f"quiet windows: {len(qr)}, view sets/s {min(qr):.2f}-{max(qr):.2f} "
              f"(median {statistics.median(qr):.2f})")
    if recovers:
        rs = sorted(recovers)
        print(f"views back to >= {FRACTION:.0%} of the reference within {WITHIN_S:.0f} s of the "
              f"node's readiness: {len(recovers)} of {len(kills)} kills (recover_s median "
              f"{statistics.median(rs):.3f}, 90th percentile {rs[int(0.9 * (len(rs) - 1))]:.3f}, "
              f"max {rs[-1]:.3f}; 0 = never below); longest view gap kill -> ready + 2 s: "
              f"median {statistics.median(stalls):.3f} s, max {max(stalls):.3f} s")
    print("by node type (kills, not back in time): " +
          ", ".join(f"{t} {n} {f}" for t, (n, f) in sorted(by_type.items())))
    if failures:
        print(f"not passed: kills {' '.join(failures[:50])}{' ...' if len(failures) > 50 else ''}")
        return 1
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2]))
