#!/usr/bin/env python3
"""Checks a skinning implementation against three.js on one character: for every clip at
several times (before the first key when the clip starts after 0, first key, 1/3, 2/3, last key,
past the end) and in the rest pose, runs

  CANDIDATE... FILE --clip I --time T -o cand.json      (e.g. `spherig pose`)
  node scripts/threejs_pose.mjs FILE --clip I --time T -o threejs.json

and compares them with scripts/compare_poses.py (three.js is the reference A).

usage: threejs_reference.py FILE --work DIR [--node-modules DIR] [--tol-frac 1e-4]
                            --candidate CMD [ARG...]
Exit 0 all match, 1 a mismatch or a failed run, 77 skipped (FILE absent, or `CANDIDATE --help`
fails or does not mention --time, as for a spherig without the pose subcommand)."""
import argparse
import json
import os
import shutil
import struct
import subprocess
import sys

SKIP = 77
HERE = os.path.dirname(os.path.abspath(__file__))


def gltf_json(path):
    with open(path, 'rb') as f:
        data = f.read()
    if data[:4] != b'glTF':
        return json.loads(data)
    off = 12
    while off + 8 <= len(data):
        length, kind = struct.unpack_from('<II', data, off)
        if kind == 0x4E4F534A:
            return json.loads(data[off + 8: off + 8 + length])
        off += 8 + length
    raise SystemExit(f'threejs_reference: {path}: GLB without a JSON chunk')


def clip_ranges(doc, path):
    """(first key, last key) of every animation, from the input accessors' min/max (required by
    the glTF spec for animation inputs)."""
    ranges = []
    for ai, anim in enumerate(doc.get('animations', [])):
        lo, hi = [], []
        for si, s in enumerate(anim['samplers']):
            acc = doc['accessors'][s['input']]
            if 'min' not in acc or 'max' not in acc:
                raise SystemExit(f'threejs_reference: {path}: animations[{ai}].samplers[{si}]: input accessor has no min/max')
            lo.append(acc['min'][0])
            hi.append(acc['max'][0])
        ranges.append((min(lo), max(hi)))
    return ranges


def sample_times(start, end):
    span = end - start
    times = [start / 2] if start > 0 else []
    times += [start, start + span / 3, start + 2 * span / 3, end, end + max(span / 2, 0.5)]
    return [repr(float(t)) for t in times]  # shortest exact text: the end is the last key itself


def run(cmd, label):
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        print(f'{label}: FAILED (exit {proc.returncode}): {" ".join(cmd)}\n{proc.stdout}{proc.stderr}'.rstrip())
        return False
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('file')
    ap.add_argument('--work', required=True, help='directory for the pose files (emptied first)')
    ap.add_argument('--node-modules', help='where three is installed (default: threejs_pose.mjs default)')
    ap.add_argument('--node', default=shutil.which('node') or 'node')
    ap.add_argument('--tol-frac', default='1e-4')
    ap.add_argument('--candidate', nargs=argparse.REMAINDER, required=True,
                    help='command prefix taking FILE --clip I --time T | --rest -o OUT (must come last)')
    args = ap.parse_args()
    sys.stdout.reconfigure(line_buffering=True)  # keep our lines in order with the children's
    name = os.path.splitext(os.path.basename(args.file))[0]

    if not os.path.isfile(args.file):
        print(f'SKIP: {args.file} is absent (shared data not installed)')
        return SKIP
    # CLI11 answers `spherig pose --help` with the main help when there is no pose subcommand.
    probe = subprocess.run(args.candidate + ['--help'], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if probe.returncode != 0 or '--time' not in probe.stdout:
        print(f'SKIP: `{" ".join(args.candidate)} --help` does not describe --time: no pose command to check yet')
        return SKIP

    threejs = [args.node, os.path.join(HERE, 'threejs_pose.mjs')]
    if args.node_modules:
        threejs += ['--node-modules', args.node_modules]
    compare = [sys.executable, os.path.join(HERE, 'compare_poses.py'), '--tol-frac', args.tol_frac]

    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    ranges = clip_ranges(gltf_json(args.file), args.file)
    listed = subprocess.run(threejs + [args.file, '--list-clips'], stdout=subprocess.PIPE, text=True)
    if listed.returncode != 0 or len(json.loads(listed.stdout)) != len(ranges):
        print(f'{name}: FAILED: three.js does not list the file\'s {len(ranges)} clips: {listed.stdout.strip()}')
        return 1
    cases = [('rest', ['--rest'])]
    for ci, (start, end) in enumerate(ranges):
        for t in sample_times(start, end):
            cases.append((f'clip{ci}_t{t}', ['--clip', str(ci), '--time', t]))

    passed = failed = 0
    for tag, pose_args in cases:
        label = f'{name} {tag}'
        ref = os.path.join(args.work, f'{tag}.threejs.json')
        cand = os.path.join(args.work, f'{tag}.candidate.json')
        ok = (run(threejs + [args.file] + pose_args + ['-o', ref], label) and
              run(args.candidate + [args.file] + pose_args + ['-o', cand], label))
        if ok:
            ok = subprocess.run(compare + ['--label', label, ref, cand]).returncode == 0
        passed += ok
        failed += not ok
    print(f'{name}: {passed} passed, {failed} failed')
    return 0 if failed == 0 else 1


if __name__ == '__main__':
    sys.exit(main())
