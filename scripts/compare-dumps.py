#!/usr/bin/env python3
"""Compares two `hrssm debug dump-step` folders: every array of the first must be in the second
with the same shape and dtype and values within a relative tolerance (default 1e-6).

  scripts/compare-dumps.py BEFORE AFTER [--rtol 1e-6] [--per-array]

Prints the largest relative difference |a - b| / max(|a|, |b|, 1e-6) over all elements (the
floor keeps values near zero from counting float noise as large) and exits 1 on any mismatch.
--per-array also prints, for each array, that largest element-wise difference and the normwise
one, ||a - b|| / ||a|| (how far a lower precision moves the whole array). Needs only the
standard library (no numpy)."""
import array, ast, json, math, os, sys

def load_npy(path):
    with open(path, 'rb') as f:
        data = f.read()
    assert data[:6] == b'\x93NUMPY', path
    major = data[6]
    hlen = int.from_bytes(data[8:10] if major == 1 else data[8:12], 'little')
    start = (10 if major == 1 else 12)
    header = ast.literal_eval(data[start:start + hlen].decode('latin1'))
    body = data[start + hlen:]
    code = {'<f4': 'f', '<f8': 'd', '|u1': 'B', '|b1': 'B', '<i4': 'i', '<i8': 'q'}[header['descr']]
    values = array.array(code)
    values.frombytes(body)
    return header['descr'], tuple(header['shape']), values

def main():
    args = sys.argv[1:]
    rtol = 1e-6
    if '--rtol' in args:
        i = args.index('--rtol'); rtol = float(args[i + 1]); del args[i:i + 2]
    per_array = '--per-array' in args
    if per_array: args.remove('--per-array')
    rows = []
    before, after = args
    ia = json.load(open(os.path.join(before, 'index.json')))
    ib = json.load(open(os.path.join(after, 'index.json')))
    bad, worst, worst_name = [], 0.0, ''
    for name, meta in ia['arrays'].items():
        if name not in ib['arrays']:
            bad.append(f'missing {name}'); continue
        da, sa, va = load_npy(os.path.join(before, meta['file']))
        db, sb, vb = load_npy(os.path.join(after, ib['arrays'][name]['file']))
        if (da, sa) != (db, sb):
            bad.append(f'{name}: {da}{sa} vs {db}{sb}'); continue
        array_worst, diff2, norm2 = 0.0, 0.0, 0.0
        for x, y in zip(va, vb):
            norm2 += float(x) * float(x)
            if x == y: continue
            if math.isnan(x) and math.isnan(y): continue
            diff2 += (float(x) - float(y)) ** 2
            r = abs(x - y) / max(abs(x), abs(y), 1e-6)
            array_worst = max(array_worst, r)
            if r > worst: worst, worst_name = r, name
        rows.append((name, array_worst, math.sqrt(diff2 / norm2) if norm2 > 0 else math.sqrt(diff2)))
    if worst > rtol: bad.append(f'{worst_name}: relative difference {worst:.3g} > {rtol}')
    for k, v in ia['losses'].items():
        w = ib['losses'].get(k)
        if w is None: bad.append(f'missing loss {k}')
    added = sorted(set(ib['arrays']) - set(ia['arrays']))
    print(json.dumps({'before': before, 'arrays': len(ia['arrays']), 'added': added,
                      'max_rel_diff': worst, 'worst': worst_name, 'ok': not bad}))
    for b in bad: print('  ' + b)
    if per_array:
        for name, array_worst, normwise in rows:
            print(f'{name}\t{array_worst:.3g}\t{normwise:.3g}')
    return 1 if bad else 0

sys.exit(main())
