#!/usr/bin/env python3
"""Compares two folders written by tools/capture-outputs.sh: every file must be byte-identical, or
differ only in numbers that agree within a relative tolerance (default 1e-12), or whose difference is
below an absolute floor (default 1e-300; e.g. --abs 1e-20 treats as equal the round-off of a
U_y element that is zero, in mm^2). Prints one line per file that differs and exits 1 if any does.
  tools/compare-outputs.py BEFORE AFTER [--rel 1e-12] [--abs 1e-300] [--list]
--list prints every number that differs beyond the tolerances, with its line."""
import os
import re
import sys

NUMBER = re.compile(r'[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?')


def files(root):
    out = []
    for d, _, names in os.walk(root):
        for n in names:
            out.append(os.path.relpath(os.path.join(d, n), root))
    return sorted(out)


def compare(a, b, rel, absolute, listing):
    if a == b:
        return None, 'identical'
    ta, tb = a.decode(errors='replace'), b.decode(errors='replace')
    if NUMBER.sub('#', ta) != NUMBER.sub('#', tb):
        la, lb = ta.splitlines(), tb.splitlines()
        for i, (x, y) in enumerate(zip(la, lb)):
            if NUMBER.sub('#', x) != NUMBER.sub('#', y):
                return f'text differs at line {i + 1}: {x!r} vs {y!r}', None
        return f'text differs (lines {len(la)} vs {len(lb)})', None
    worst = 0.0
    bad = []
    for line_a, line_b in zip(ta.splitlines(), tb.splitlines()):
        for x, y in zip(NUMBER.findall(line_a), NUMBER.findall(line_b)):
            fx, fy = float(x), float(y)
            if fx == fy or abs(fx - fy) <= absolute:
                continue
            d = abs(fx - fy) / max(abs(fx), abs(fy), 1e-300)
            worst = max(worst, d)
            if d > rel:
                bad.append(f'    {x} -> {y} in: {line_b.strip()[:110]}')
    if worst > rel:
        return f'numbers differ by {worst:.3g} relative (> {rel:g})' + ('\n' + '\n'.join(bad) if listing else ''), None
    return None, f'numbers within {worst:.3g} relative'


def main():
    args = sys.argv[1:]
    def option(name, default):
        if name in args:
            i = args.index(name)
            value = float(args[i + 1])
            del args[i:i + 2]
            return value
        return default
    rel = option('--rel', 1e-12)
    absolute = option('--abs', 1e-300)
    listing = '--list' in args
    if listing:
        args.remove('--list')
    before, after = args
    fa, fb = files(before), files(after)
    bad = 0
    for missing in sorted(set(fa) ^ set(fb)):
        print(f'{missing}: only in {"before" if missing in fa else "after"}')
        bad += 1
    kinds = {}
    for f in sorted(set(fa) & set(fb)):
        with open(os.path.join(before, f), 'rb') as x, open(os.path.join(after, f), 'rb') as y:
            err, kind = compare(x.read(), y.read(), rel, absolute, listing)
        if err:
            print(f'{f}: {err}')
            bad += 1
        else:
            kinds.setdefault(kind.split(' within')[0], []).append((f, kind))
    for k, v in kinds.items():
        print(f'{len(v)} files {k}' + ('' if k == 'identical' else ': ' + ', '.join(f'{f} ({w})' for f, w in v)))
    print(f'{len(set(fa) & set(fb)) - bad} passed, {bad} failed')
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
