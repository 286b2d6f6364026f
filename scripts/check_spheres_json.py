#!/usr/bin/env python3
"""Checks a `spherig fit` output against the required structure of docs/spheres.schema.json
(standard library only: required keys, types, order, and that every sphere's region exists).
Usage: check_spheres_json.py spheres.json [--max-spheres N]"""
import json
import sys


def fail(msg):
    print(f"check_spheres_json: {msg}")
    sys.exit(1)


def main():
    if len(sys.argv) < 2:
        fail("usage: check_spheres_json.py spheres.json [--max-spheres N]")
    path = sys.argv[1]
    limit = int(sys.argv[sys.argv.index('--max-spheres') + 1]) if '--max-spheres' in sys.argv else None
    schema = json.load(open(__file__.rsplit('/scripts/', 1)[0] + '/docs/spheres.schema.json'))
    doc = json.load(open(path))
    for key in schema['required']:
        if key not in doc:
            fail(f"{path}: missing '{key}'")
    if doc['version'] != 1 or doc['pose'] != 'bind':
        fail(f"{path}: version {doc['version']} pose {doc['pose']}")
    for key in schema['properties']['parameters']['required']:
        if key not in doc['parameters']:
            fail(f"{path}: parameters: missing '{key}'")
    names = [r['name'] for r in doc['regions']]
    order = {n: i for i, n in enumerate(names)}
    required = schema['properties']['spheres']['items']['required']
    previous = None
    for i, s in enumerate(doc['spheres']):
        for key in required:
            if key not in s:
                fail(f"{path}: spheres[{i}]: missing '{key}'")
        if len(s['center']) != 3 or not s['radius'] >= 0 or s['region'] not in order:
            fail(f"{path}: spheres[{i}]: bad centre, radius or region")
        if not s['contacts'] or any(len(c) != 3 for c in s['contacts']):
            fail(f"{path}: spheres[{i}]: contacts must be [triangle, u, v] triples")
        key = (order[s['region']], s['level'] if s['level'] >= 0 else 1 << 30)
        if previous is not None and key < previous:
            fail(f"{path}: spheres[{i}]: out of the documented order")
        previous = key
    if limit is not None and len(doc['spheres']) > limit:
        fail(f"{path}: {len(doc['spheres'])} spheres over the budget {limit}")
    if doc['metrics']['sphere_count'] != len(doc['spheres']):
        fail(f"{path}: metrics.sphere_count disagrees with the sphere list")
    print(f"{path}: {len(doc['spheres'])} spheres in {len(names)} regions: ok")


main()
