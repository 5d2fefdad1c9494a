#!/usr/bin/env python3
"""Compare a run_carry.sh output with the model's own runs (runs/base-*.txt).

The base runs are the committed model's (session 22; they equal docs/adaptation-table.md):
"at seed r05 r10 o05 o10" per line, the deformations' with the channel after the seed.
Prints per channel the ratios within 1.2x the limit (of 192), the pooled RMS ratio per
seed set at 0.5/1.0 s, and every run above 1.2x in either.

    python3 compare_carry.py runs/carry-known.txt
"""
import os
D = os.path.dirname(os.path.abspath(__file__))
import sys, math
base = {}
for l in open(D + '/runs/base-yaw.txt'):
    f = l.split(); base[('yaw', int(f[0]), int(f[1]))] = tuple(map(float, f[2:6]))
for l in open(D + '/runs/base-deformations.txt'):
    f = l.split(); base[(f[2], int(f[0]), int(f[1]))] = tuple(map(float, f[3:7]))
for l in open(D + '/runs/base-roll.txt'):
    f = l.split(); base[('roll', int(f[0]), int(f[1]))] = tuple(map(float, f[2:6]))
new = {}
for l in open(sys.argv[1]):
    f = l.split(); new[(f[2], int(f[0]), int(f[1]))] = tuple(map(float, f[3:5]))
for ch in ('roll', 'yaw', 'def_transverse', 'def_mast'):
    ks = sorted(k for k in new if k[0] == ch)
    def cnt(d, i): return sum(1 for k in ks for j in i if d[k][j] <= 1.2)
    print(ch, 'within 1.2: base', cnt(base, (0, 1)), 'carry', cnt(new, (0, 1)), 'of', 2 * len(ks))
    for s0 in (1, 13, 25, 37):
        sk = [k for k in ks if s0 <= k[2] < s0 + 12]
        pb = [math.sqrt(sum(base[k][j] ** 2 for k in sk) / len(sk)) for j in (0, 1)]
        pn = [math.sqrt(sum(new[k][j] ** 2 for k in sk) / len(sk)) for j in (0, 1)]
        print('  seeds %d-%d pooled base %.3f/%.3f carry %.3f/%.3f' % (s0, s0 + 11, *pb, *pn))
    for k in ks:
        if max(base[k][:2]) > 1.2 or max(new[k]) > 1.2:
            print('   ', k, 'base %.2f/%.2f (oracle %.2f/%.2f)' % base[k], 'carry %.2f/%.2f' % new[k])
