#!/usr/bin/env python3
"""Compares two pose files of the `spherig pose` format
  {"meshes":[{"mesh":M,"primitive":P,"positions":[x,y,z,...]}]}
A is the reference. They must hold the same (mesh, primitive) entries with the same vertex
counts, and every coordinate must agree to tol-frac x the diagonal of the bounding box of all of
A's positions. Prints one line with the largest error, where it is and its ratio to the bound.
Exit 0 on a match, 1 on a mismatch, 2 on unreadable input.

usage: compare_poses.py A.json B.json [--tol-frac 1e-4] [--label TEXT]"""
import argparse
import json
import math
import sys


def load(path):
    try:
        with open(path) as f:
            doc = json.load(f)
        entries = {}
        for i, e in enumerate(doc['meshes']):
            key = (int(e['mesh']), int(e['primitive']))
            pos = e['positions']
            if key in entries:
                raise ValueError(f'meshes[{i}]: mesh {key[0]} primitive {key[1]} appears twice')
            if len(pos) % 3:
                raise ValueError(f'meshes[{i}]: {len(pos)} coordinates is not a multiple of 3')
            if not all(isinstance(x, (int, float)) and math.isfinite(x) for x in pos):
                raise ValueError(f'meshes[{i}]: a coordinate is not a finite number')
            entries[key] = pos
        return entries
    except (OSError, ValueError, KeyError, TypeError) as e:
        print(f'compare_poses: {path}: {e}', file=sys.stderr)
        sys.exit(2)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('a', help='reference pose JSON')
    ap.add_argument('b', help='pose JSON to check')
    ap.add_argument('--tol-frac', type=float, default=1e-4, help='tolerance as a fraction of the bbox diagonal of A')
    ap.add_argument('--label', default='', help='prefix for the result line')
    args = ap.parse_args()
    label = f'{args.label}: ' if args.label else ''
    a, b = load(args.a), load(args.b)

    if a.keys() != b.keys():
        only_a = sorted(a.keys() - b.keys())
        only_b = sorted(b.keys() - a.keys())
        print(f'{label}MISMATCH (mesh, primitive) sets differ: only in A {only_a}, only in B {only_b}')
        return 1
    for key in sorted(a):
        if len(a[key]) != len(b[key]):
            print(f'{label}MISMATCH mesh {key[0]} primitive {key[1]}: {len(a[key]) // 3} vertices in A, {len(b[key]) // 3} in B')
            return 1

    lo = [math.inf] * 3
    hi = [-math.inf] * 3
    for pos in a.values():
        for k in range(3):
            c = pos[k::3]
            if c:
                lo[k] = min(lo[k], min(c))
                hi[k] = max(hi[k], max(c))
    if not math.isfinite(lo[0]):
        print(f'{label}MISMATCH A has no vertices')
        return 1
    diag = math.sqrt(sum((h - l) ** 2 for l, h in zip(lo, hi)))
    bound = args.tol_frac * diag

    worst, where = -1.0, None
    for key in sorted(a):
        for i, (x, y) in enumerate(zip(a[key], b[key])):
            d = abs(x - y)
            if d > worst:
                worst, where = d, (key, i // 3, 'xyz'[i % 3])
    (mesh, prim), vertex, axis = where
    ratio = worst / diag if diag > 0 else (0.0 if worst == 0 else math.inf)
    v = slice(3 * vertex, 3 * vertex + 3)
    verdict = 'ok' if worst <= bound else 'MISMATCH'
    print(f'{label}{verdict} max |A-B| = {worst:.3g} at mesh {mesh} primitive {prim} vertex {vertex} {axis} '
          f'(A {a[(mesh, prim)][v]}, B {b[(mesh, prim)][v]}) = {ratio:.3g} x bbox diagonal {diag:.6g} '
          f'(limit {args.tol_frac:g} x diagonal = {bound:.3g})')
    return 0 if worst <= bound else 1


if __name__ == '__main__':
    sys.exit(main())
