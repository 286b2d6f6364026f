#!/usr/bin/env node
// Independent skinning reference: world-space skinned vertex positions computed by three.js
// (GLTFLoader, AnimationMixer, SkinnedMesh.getVertexPosition), in the same JSON as `spherig pose`:
//   {"meshes":[{"mesh":M,"primitive":P,"positions":[x,y,z,...]}]}
// one entry per primitive of every skinned mesh node, vertices in POSITION accessor order.
//
// Usage: node threejs_pose.mjs FILE (--clip INDEX --time T | --rest) -o OUT.json
//          [--node-modules DIR]   (where `three` is installed; else $SPHERIG_THREEJS_NODE_MODULES,
//                                  else ../build/threejs/node_modules next to this script)
//          [--raw-quaternions]    (use stored rotations as they are; see normalizeRotations)
//        node threejs_pose.mjs FILE --list-clips    (prints [{"index","name","duration"}])
//
// --time T is on the clip's own glTF time axis (the stored key times): three.js keeps those times
// unshifted, evaluates before the first key as the first value and clamps T to the clip duration
// (its last key time), so times outside the keys hold the end values.
// --rest skins with the default node pose (no clip applied): the world-space rest pose.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

function usage(message) {
  process.stderr.write(`threejs_pose: ${message}\n` +
    'usage: threejs_pose.mjs FILE (--clip INDEX --time T | --rest | --list-clips) [-o OUT.json] [--node-modules DIR]\n');
  process.exit(2);
}

function parseArgs(argv) {
  const args = { file: null, clip: 0, time: null, rest: false, listClips: false, out: null, nodeModules: null, rawQuaternions: false };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const value = () => { if (i + 1 >= argv.length) usage(`${a} needs a value`); return argv[++i]; };
    if (a === '--clip') args.clip = Number(value());
    else if (a === '--time') args.time = Number(value());
    else if (a === '--rest') args.rest = true;
    else if (a === '--list-clips') args.listClips = true;
    else if (a === '--raw-quaternions') args.rawQuaternions = true;
    else if (a === '-o' || a === '--output') args.out = value();
    else if (a === '--node-modules') args.nodeModules = value();
    else if (a.startsWith('-')) usage(`unknown option ${a}`);
    else if (args.file === null) args.file = a;
    else usage(`unexpected argument ${a}`);
  }
  if (args.file === null) usage('no FILE');
  if (!args.listClips && !args.rest && (args.time === null || !Number.isFinite(args.time))) usage('need --time T or --rest');
  if (!Number.isInteger(args.clip) || args.clip < 0) usage('--clip must be a non-negative integer index');
  return args;
}

// Reads a .glb or .gltf into {json, bin} with every buffer (GLB chunk, data URI, external file)
// merged into the one binary chunk, so the loader needs neither file system nor fetch.
export function readGltf(file) {
  const data = fs.readFileSync(file);
  let json = null;
  let glbBin = null;
  if (data.length >= 12 && data.toString('latin1', 0, 4) === 'glTF') {
    for (let off = 12; off + 8 <= data.length;) {
      const length = data.readUInt32LE(off);
      const type = data.readUInt32LE(off + 4);
      const chunk = data.subarray(off + 8, off + 8 + length);
      if (type === 0x4e4f534a) json = JSON.parse(chunk.toString('utf8'));
      else if (type === 0x004e4942 && glbBin === null) glbBin = chunk;
      off += 8 + length;
    }
    if (json === null) throw new Error(`${file}: GLB has no JSON chunk`);
  } else {
    json = JSON.parse(data.toString('utf8'));
  }
  const buffers = (json.buffers ?? []).map((buffer, i) => {
    if (buffer.uri === undefined) {
      if (glbBin === null) throw new Error(`${file}: buffers[${i}] has no uri and there is no GLB binary chunk`);
      return glbBin;
    }
    if (buffer.uri.startsWith('data:')) return Buffer.from(buffer.uri.slice(buffer.uri.indexOf(',') + 1), 'base64');
    return fs.readFileSync(path.join(path.dirname(file), decodeURIComponent(buffer.uri)));
  });
  const bases = [];
  let total = 0;
  for (const b of buffers) {
    bases.push(total);
    total += Math.ceil(b.length / 8) * 8;  // keeps every view's alignment
  }
  const bin = Buffer.alloc(total);
  buffers.forEach((b, i) => b.copy(bin, bases[i]));
  for (const view of json.bufferViews ?? []) {
    view.byteOffset = (view.byteOffset ?? 0) + bases[view.buffer];
    view.buffer = 0;
  }
  json.buffers = buffers.length ? [{ byteLength: total }] : undefined;
  return { json, bin: buffers.length ? bin : null };
}

// Removes images, textures and texture references (Node has no DOM to decode images; they do
// not affect positions). Material count is kept so primitives' material indices stay valid.
export function stripTextures(json) {
  delete json.images;
  delete json.textures;
  delete json.samplers;
  if (json.materials) json.materials = json.materials.map((m) => (m.name !== undefined ? { name: m.name } : {}));
}

// Packs {json, bin} as a GLB ArrayBuffer for GLTFLoader.parse.
export function toGlb(json, bin) {
  const pad = (buf, byte) => Buffer.concat([buf, Buffer.alloc((4 - (buf.length % 4)) % 4, byte)]);
  const jsonChunk = pad(Buffer.from(JSON.stringify(json), 'utf8'), 0x20);
  const header = (len, type) => { const h = Buffer.alloc(8); h.writeUInt32LE(len, 0); h.writeUInt32LE(type, 4); return h; };
  const parts = [header(jsonChunk.length, 0x4e4f534a), jsonChunk];
  if (bin !== null) {
    const binChunk = pad(Buffer.from(bin), 0);
    parts.push(header(binChunk.length, 0x004e4942), binChunk);
  }
  const body = Buffer.concat(parts);
  const top = Buffer.alloc(12);
  top.write('glTF', 0, 'latin1');
  top.writeUInt32LE(2, 4);
  top.writeUInt32LE(12 + body.length, 8);
  const glb = Buffer.concat([top, body]);
  return glb.buffer.slice(glb.byteOffset, glb.byteOffset + glb.length);
}

// glTF requires unit rotation quaternions, but three.js uses stored ones as they are, and a
// non-unit quaternion becomes a scaled, sheared matrix (SimpleSkin's keys are off by 2.3e-4,
// i.e. a 3e-4 distortion). Normalising the node rotations and the LINEAR/STEP rotation keys makes
// three.js compute the pose the file means; its CUBICSPLINE interpolant normalises by itself.
function normalizeRotations(gltf) {
  gltf.scene.traverse((object) => object.quaternion.normalize());
  for (const clip of gltf.animations) {
    for (const track of clip.tracks) {
      if (track.ValueTypeName !== 'quaternion' || track.createInterpolant.isInterpolantFactoryMethodGLTFCubicSpline) continue;
      const v = track.values;
      for (let i = 0; i + 4 <= v.length; i += 4) {
        const n = Math.hypot(v[i], v[i + 1], v[i + 2], v[i + 3]);
        if (n > 0) for (let k = 0; k < 4; k++) v[i + k] /= n;
      }
    }
  }
}

export async function importThree(nodeModules) {
  // Both imports must resolve to the same module URL, or three.js would be loaded twice.
  const root = path.join(nodeModules, 'three');
  if (!fs.existsSync(path.join(root, 'package.json'))) {
    throw new Error(`three.js not found in ${nodeModules} (run: npm ci --prefix DIR with scripts/package.json)`);
  }
  const THREE = await import(pathToFileURL(path.join(root, 'build', 'three.module.js')).href);
  const { GLTFLoader } = await import(pathToFileURL(path.join(root, 'examples', 'jsm', 'loaders', 'GLTFLoader.js')).href);
  return { THREE, GLTFLoader, version: JSON.parse(fs.readFileSync(path.join(root, 'package.json'))).version };
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  const here = path.dirname(fileURLToPath(import.meta.url));
  const nodeModules = args.nodeModules ?? process.env.SPHERIG_THREEJS_NODE_MODULES ??
    path.join(here, '..', 'build', 'threejs', 'node_modules');
  const { THREE, GLTFLoader } = await importThree(nodeModules);

  const { json, bin } = readGltf(args.file);
  stripTextures(json);
  const gltf = await new GLTFLoader().parseAsync(toGlb(json, bin), '');
  if (!args.rawQuaternions) normalizeRotations(gltf);

  if (args.listClips) {
    const clips = gltf.animations.map((c, index) => ({ index, name: c.name, duration: c.duration }));
    process.stdout.write(JSON.stringify(clips) + '\n');
    return;
  }

  const scene = gltf.scene;
  if (!args.rest) {
    if (args.clip >= gltf.animations.length) {
      throw new Error(`${args.file}: clip ${args.clip} out of range (${gltf.animations.length} clips)`);
    }
    const mixer = new THREE.AnimationMixer(scene);
    const action = mixer.clipAction(gltf.animations[args.clip]);
    // LoopOnce alone disables the action once T reaches the end (the pose would snap back to
    // rest); clampWhenFinished keeps the last values applied.
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    mixer.setTime(args.time);
  }
  scene.updateMatrixWorld(true);

  const associations = gltf.parser.associations;
  const meshes = [];
  const seen = new Set();
  let failure = null;
  scene.traverse((object) => {
    if (!object.isSkinnedMesh || failure) return;
    const mapping = associations.get(object);
    if (!mapping || mapping.meshes === undefined || mapping.primitives === undefined) {
      failure = `${args.file}: skinned mesh "${object.name}" has no glTF mesh/primitive association`;
      return;
    }
    const key = `${mapping.meshes}/${mapping.primitives}`;
    if (seen.has(key)) {
      failure = `${args.file}: meshes[${mapping.meshes}] primitive ${mapping.primitives} is instanced by more than one skinned node`;
      return;
    }
    seen.add(key);
    const position = object.geometry.attributes.position;
    const out = new Array(position.count * 3);
    const v = new THREE.Vector3();
    for (let i = 0; i < position.count; i++) {
      {
        // Mesh-local skinned position (bindMatrixInverse * sum_j w_j B_j bindMatrix v; GLTFLoader
        // binds with an identity bind matrix and "attached" mode keeps bindMatrixInverse equal
        // to matrixWorld^-1), then matrixWorld as the renderer's model matrix: the mesh node's
        // own transform cancels, as the glTF spec requires.
        object.getVertexPosition(i, v);
        v.applyMatrix4(object.matrixWorld);
      }
      out[3 * i] = v.x;
      out[3 * i + 1] = v.y;
      out[3 * i + 2] = v.z;
    }
    meshes.push({ mesh: mapping.meshes, primitive: mapping.primitives, positions: out });
  });
  if (failure) throw new Error(failure);
  if (meshes.length === 0) throw new Error(`${args.file}: no skinned mesh`);
  meshes.sort((a, b) => a.mesh - b.mesh || a.primitive - b.primitive);

  const text = JSON.stringify({ meshes }) + '\n';
  if (args.out) fs.writeFileSync(args.out, text);
  else process.stdout.write(text);
}

// Run as a script (not when imported for its helpers, e.g. by threejs_spheres.mjs).
if (process.argv[1] && import.meta.url === pathToFileURL(path.resolve(process.argv[1])).href) {
  main().catch((error) => {
    process.stderr.write(`threejs_pose: ${error.message ?? error}\n`);
    process.exit(1);
  });
}
