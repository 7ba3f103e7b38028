// Loads a .glb with three.js's GLTFLoader in node, as a web viewer would, and prints
// what it built as one JSON line: the skinned meshes (vertex count, attributes, bones),
// the base-colour texture's size when there is one. Exit 0 when the loader finished,
// 1 when it reported an error (printed), 2 on bad arguments.
//
//   node tools/threejs_load/load_glb.mjs FILE.glb
//
// node has no DOM: the loader's image path (fetch a blob: URL, createImageBitmap) is
// served by node's own Blob registry and a PNG header reader, so the texture is found
// and sized exactly as in a browser, without decoding its pixels.
import { readFileSync } from 'node:fs';
import { resolveObjectURL } from 'node:buffer';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

const file = process.argv[2];
if (!file) {
  console.error('usage: node load_glb.mjs FILE.glb');
  process.exit(2);
}
globalThis.self = globalThis;
const realFetch = globalThis.fetch;
globalThis.fetch = async (url, options) => {
  if (typeof url === 'string' && url.startsWith('blob:')) {
    const blob = resolveObjectURL(url);
    if (!blob) throw new Error(`no blob behind ${url}`);
    return new Response(blob);
  }
  return realFetch(url, options);
};
globalThis.createImageBitmap = async (blob) => {
  const bytes = Buffer.from(await blob.arrayBuffer());
  const png = bytes.length > 24 && bytes.readUInt32BE(0) === 0x89504e47 && bytes.toString('ascii', 12, 16) === 'IHDR';
  if (!png) throw new Error('the texture is not a PNG');
  return { width: bytes.readUInt32BE(16), height: bytes.readUInt32BE(20), close() {} };
};

const data = readFileSync(file);
const buffer = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);
new GLTFLoader().parse(buffer, '', (gltf) => {
  const meshes = [];
  gltf.scene.traverse((o) => {
    if (!o.isMesh) return;
    const g = o.geometry;
    const map = o.material && o.material.map;
    meshes.push({
      name: o.name,
      skinned: !!o.isSkinnedMesh,
      bones: o.isSkinnedMesh ? o.skeleton.bones.length : 0,
      vertices: g.attributes.position.count,
      triangles: g.index ? g.index.count / 3 : g.attributes.position.count / 3,
      attributes: Object.keys(g.attributes).sort(),
      vertex_colors: !!(o.material && o.material.vertexColors),
      texture: map && map.image ? { width: map.image.width, height: map.image.height } : null,
    });
  });
  console.log(JSON.stringify({ file, meshes }));
}, (error) => {
  console.error(`three.js could not load ${file}: ${error && error.message ? error.message : error}`);
  process.exit(1);
});
