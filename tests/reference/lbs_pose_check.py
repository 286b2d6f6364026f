#!/usr/bin/env python3
"""Test-only check of the three.js reference itself: a direct reading of the glTF 2.0 spec
(animation sampling, node hierarchy, linear blend skinning) in plain Python, writing the
`spherig pose` JSON. Slow and LINEAR/STEP only; it exists to show that scripts/threejs_pose.mjs
maps meshes, times and spaces right, not to check spherig.

usage: lbs_pose_check.py FILE (--clip INDEX --time T | --rest) -o OUT.json

Reads files with /work/shared/data/tools/gltfstats.py (the shared data's own stdlib reader),
found through --tools DIR."""
import argparse
import json
import math
import sys


def slerp(a, b, u):
    a = normalized(a)
    b = normalized(b)
    d = sum(x * y for x, y in zip(a, b))
    if d < 0:  # shortest path
        b = [-x for x in b]
        d = -d
    if d > 1 - 1e-12:
        return normalized([x + u * (y - x) for x, y in zip(a, b)])
    th = math.acos(min(1.0, d))
    s0 = math.sin((1 - u) * th) / math.sin(th)
    s1 = math.sin(u * th) / math.sin(th)
    return normalized([s0 * x + s1 * y for x, y in zip(a, b)])


def normalized(q):
    n = math.sqrt(sum(x * x for x in q))
    return [x / n for x in q]


def sample(times, values, interpolation, path, t):
    """Value of one channel at t; outside the keys the end values hold (glTF spec)."""
    if interpolation not in ('LINEAR', 'STEP'):
        raise SystemExit(f'lbs_pose_check: {interpolation} sampling is not implemented here')
    if path == 'rotation':
        values = [normalized(q) for q in values]  # glTF rotations are unit quaternions
    if t <= times[0]:
        return values[0]
    if t >= times[-1]:
        return values[-1]
    k = max(i for i in range(len(times) - 1) if times[i] <= t)
    if interpolation == 'STEP':
        return values[k]
    u = (t - times[k]) / (times[k + 1] - times[k])
    if path == 'rotation':
        return slerp(values[k], values[k + 1], u)
    return [x + u * (y - x) for x, y in zip(values[k], values[k + 1])]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('file')
    ap.add_argument('--clip', type=int, default=0)
    ap.add_argument('--time', type=float)
    ap.add_argument('--rest', action='store_true')
    ap.add_argument('-o', '--output', required=True)
    ap.add_argument('--tools', default='/work/shared/data/tools')
    args = ap.parse_args()
    sys.path.insert(0, args.tools)
    import gltfstats as g  # noqa: E402

    j, bufs = g.load(args.file)
    nodes = j['nodes']
    local = [dict(translation=n.get('translation', [0, 0, 0]), rotation=normalized(n.get('rotation', [0, 0, 0, 1])),
                  scale=n.get('scale', [1, 1, 1])) if 'matrix' not in n else None for n in nodes]
    if not args.rest:
        anim = j['animations'][args.clip]
        for c in anim['channels']:
            path = c['target']['path']
            if path not in ('translation', 'rotation', 'scale') or 'node' not in c['target']:
                continue
            s = anim['samplers'][c['sampler']]
            times = [r[0] for r in g.read_accessor(j, bufs, s['input'])]
            values = g.read_accessor(j, bufs, s['output'])
            local[c['target']['node']][path] = sample(times, values, s.get('interpolation', 'LINEAR'), path, args.time)
    parent = {c: i for i, n in enumerate(nodes) for c in n.get('children', [])}
    world = {}

    def global_matrix(i):
        if i not in world:
            m = g.trs(nodes[i] if local[i] is None else local[i])
            world[i] = g.matmul(global_matrix(parent[i]), m) if i in parent else m
        return world[i]

    scene = j['scenes'][j.get('scene', 0)]
    in_scene = set()
    stack = list(scene['nodes'])
    while stack:
        i = stack.pop()
        in_scene.add(i)
        stack.extend(nodes[i].get('children', []))
    out = []
    for ni in sorted(in_scene):
        n = nodes[ni]
        if 'mesh' not in n or 'skin' not in n:
            continue
        skin = j['skins'][n['skin']]
        ibm = g.read_accessor(j, bufs, skin['inverseBindMatrices']) if 'inverseBindMatrices' in skin else [g.trs({})] * len(skin['joints'])
        joint = [g.matmul(global_matrix(jn), ibm[k]) for k, jn in enumerate(skin['joints'])]
        for pi, p in enumerate(j['meshes'][n['mesh']]['primitives']):
            pos = g.read_accessor(j, bufs, p['attributes']['POSITION'])
            J = g.read_accessor(j, bufs, p['attributes']['JOINTS_0'])
            W = g.read_accessor(j, bufs, p['attributes']['WEIGHTS_0'])
            flat = []
            for v, jv, wv in zip(pos, J, W):
                total = sum(wv)
                acc = [0.0, 0.0, 0.0]
                for jj, w in zip(jv, wv):
                    if w:
                        q = g.xform(joint[int(jj)], v)
                        acc = [a + w / total * b for a, b in zip(acc, q)]
                flat.extend(acc)
            out.append({'mesh': n['mesh'], 'primitive': pi, 'positions': flat})
    out.sort(key=lambda e: (e['mesh'], e['primitive']))
    with open(args.output, 'w') as f:
        json.dump({'meshes': out}, f)


if __name__ == '__main__':
    main()
