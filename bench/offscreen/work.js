// The same WebGL work on main thread or in a worker (OffscreenCanvas): context, resize, 9 programs, an 871k-triangle
// mesh uploaded and drawn 3 times.
import * as THREE from 'three';
export async function run(canvas, log) {
  const t = {};
  let t0 = performance.now();
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  t.context = performance.now() - t0;
  t0 = performance.now();
  renderer.setSize(1100, 700, false);
  renderer.getContext().getError();
  t.resize = performance.now() - t0;
  const camera = new THREE.PerspectiveCamera(40, 1100 / 700, 0.01, 100);
  camera.position.set(0, 0, 3);
  const scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x303040, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.8);
  camera.add(sun);
  scene.add(camera);
  const n = 871414;
  const pos = new Float32Array(n * 9);
  let s = 1;
  const rnd = () => (s = (Math.imul(s, 1664525) + 1013904223) >>> 0) / 2 ** 32;
  for (let i = 0; i < n; i++) {
    const x = rnd() * 2 - 1,
      y = rnd() * 2 - 1;
    for (let v = 0; v < 3; v++) {
      pos[9 * i + 3 * v] = x + 0.01 * rnd();
      pos[9 * i + 3 * v + 1] = y + 0.01 * rnd();
      pos[9 * i + 3 * v + 2] = 0.01 * rnd();
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setAttribute('normal', new THREE.BufferAttribute(new Float32Array(n * 9).fill(0.5), 3));
  g.boundingSphere = new THREE.Sphere(new THREE.Vector3(), 2);
  scene.add(new THREE.Mesh(g, new THREE.MeshStandardMaterial({ side: THREE.DoubleSide })));
  const line = () => {
    const b = new THREE.BufferGeometry();
    b.setAttribute('position', new THREE.BufferAttribute(new Float32Array([0, 0, 0, 1, 1, 1]), 3));
    return b;
  };
  scene.add(new THREE.Line(line(), new THREE.LineBasicMaterial({})));
  scene.add(new THREE.Line(line(), new THREE.LineBasicMaterial({ vertexColors: true })));
  const dl = new THREE.Line(line(), new THREE.LineDashedMaterial({}));
  dl.computeLineDistances();
  scene.add(dl);
  scene.add(new THREE.Points(line(), new THREE.PointsMaterial({ size: 4 })));
  scene.add(new THREE.Mesh(new THREE.OctahedronGeometry(0.1), new THREE.MeshBasicMaterial({ transparent: true })));
  t0 = performance.now();
  for (let f = 0; f < 3; f++) {
    const a = performance.now();
    renderer.render(scene, camera);
    renderer.getContext().finish?.();
    renderer.getContext().getError();
    t[`frame${f}`] = performance.now() - a;
    await new Promise((r) => setTimeout(r, 0));
  }
  t.total = performance.now() - t0 + t.context + t.resize;
  for (const k in t) t[k] = Math.round(t[k]);
  log(t);
}
