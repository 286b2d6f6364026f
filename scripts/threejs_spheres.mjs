#!/usr/bin/env node
// Plays an animated glTF written by `spherig play --export` in three.js (GLTFLoader +
// AnimationMixer, as a viewer would) and compares every sphere node, at every frame of
// `spherig play --dump-spheres`, with the spheres spherig computed: node position = centre and
// uniform node scale = radius (model space: the sphere nodes sit at the scene root), and each
// contact child's scale 0 or 1.02 (STEP track: hidden, or 2 % larger than its sphere). Exit 1 on any mismatch beyond 1e-5 × the
// spheres' extent, with one line per problem (at most 10).
//
// Usage: node threejs_spheres.mjs FILE.glb --dump frames.jsonl [--node-modules DIR]
//        (DIR: where `three` is installed, as for threejs_pose.mjs)
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { importThree, readGltf, stripTextures, toGlb } from './threejs_pose.mjs';

const kContactScale = 1.02;  // gltf_export.h: the contact child is 2 % larger than its sphere

async function main() {
  const argv = process.argv.slice(2);
  let file = null, dump = null, nodeModules = null;
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--dump') dump = argv[++i];
    else if (argv[i] === '--node-modules') nodeModules = argv[++i];
    else file = argv[i];
  }
  if (!file || !dump) throw new Error('usage: threejs_spheres.mjs FILE.glb --dump frames.jsonl [--node-modules DIR]');
  const here = path.dirname(fileURLToPath(import.meta.url));
  const { THREE, GLTFLoader } = await importThree(nodeModules ?? path.join(here, '..', 'build', 'threejs', 'node_modules'));
  const { json, bin } = readGltf(file);
  stripTextures(json);
  const gltf = await new GLTFLoader().parseAsync(toGlb(json, bin), '');

  const spheres = [], contacts = [];
  gltf.scene.traverse((o) => {
    const m = /^sphere_(\d+)_(.*)$/.exec(o.name);
    if (!m) return;
    if (m[2] === 'contact') contacts.push(o);
    else spheres[Number(m[1])] = o;
  });
  const frames = fs.readFileSync(dump, 'utf8').split('\n').filter((l) => l.trim()).map((l) => JSON.parse(l));
  if (frames.length === 0) throw new Error(`${dump}: no frames`);
  let lo = Infinity, hi = -Infinity;
  for (const s of frames[0].spheres) for (let k = 0; k < 3; k++) lo = Math.min(lo, s[k] - s[3]), hi = Math.max(hi, s[k] + s[3]);
  const tolerance = 1e-5 * (hi - lo);

  const problems = [];
  let compared = 0, contactOn = 0;
  const mixer = new THREE.AnimationMixer(gltf.scene);
  for (const f of frames) {
    if (f.spheres.length !== spheres.length) problems.push(`${f.clip} t ${f.t}: ${f.spheres.length} spheres, the file has ${spheres.length}`);
    const clip = gltf.animations[f.clip_index];
    if (!clip) {
      problems.push(`${f.clip}: no animation ${f.clip_index}`);
      continue;
    }
    mixer.stopAllAction();
    const action = mixer.clipAction(clip);
    action.reset();
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    mixer.setTime(f.t);
    f.spheres.forEach((s, k) => {
      const node = spheres[k];
      if (!node) return;
      const d = Math.max(Math.abs(node.position.x - s[0]), Math.abs(node.position.y - s[1]), Math.abs(node.position.z - s[2]),
                         Math.abs(node.scale.x - s[3]), Math.abs(node.scale.y - s[3]), Math.abs(node.scale.z - s[3]));
      if (d > tolerance) problems.push(`${f.clip} t ${f.t} sphere ${k}: three.js (${node.position.toArray()}, ${node.scale.x}) vs spherig (${s})`);
      ++compared;
    });
    for (const c of contacts) {
      const on = Math.abs(c.scale.x - kContactScale) < 1e-6;
      if (c.scale.x !== 0 && !on) problems.push(`${f.clip} t ${f.t} ${c.name}: contact scale ${c.scale.x}`);
      contactOn += on;
    }
  }
  console.log(`${file}: three.js ${THREE.REVISION}, ${gltf.animations.length} animations, ${spheres.length} sphere nodes; ` +
              `${frames.length} frames, ${compared} spheres compared (tolerance ${tolerance.toExponential(2)}), ` +
              `${contactOn} contact highlights on, ${problems.length} problems`);
  for (const p of problems.slice(0, 10)) console.log(`  ${p}`);
  process.exit(problems.length ? 1 : 0);
}

main().catch((error) => {
  process.stderr.write(`threejs_spheres: ${error.message ?? error}\n`);
  process.exit(1);
});
