/**
 * The object mirror (src/view/object-mirror.ts): the renderer's copy of the page's three.js objects. The oracle is
 * the page's object itself: after any sequence of mutations and one diff applied (through structuredClone, as a
 * postMessage would carry it), a snapshot of what three.js draws from (tree, matrices, visibility, geometry arrays,
 * draw ranges, instances, material settings and textures) read off both trees must be equal.
 */
import fc from 'fast-check';
import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import { MirrorSink, MirrorSource, assertMirrorable, type MirrorOp } from '../../src/view/object-mirror';

/** What three.js draws from, read off an object tree (world matrices: the renderer composes them). */
function snapshot(root: THREE.Object3D): unknown {
  root.updateMatrixWorld(true);
  const mat = (m: THREE.Material) => {
    const r = m as unknown as Record<string, unknown>;
    const out: Record<string, unknown> = { type: m.type };
    for (const k of ['opacity', 'transparent', 'visible', 'depthTest', 'depthWrite', 'side', 'size', 'dashSize']) {
      out[k] = r[k];
    }
    if (r.color instanceof THREE.Color) out.color = r.color.toArray();
    const map = r.map as THREE.DataTexture | null | undefined;
    if (map) out.map = { data: Array.from(map.image.data as Uint8Array), w: map.image.width };
    return out;
  };
  const node = (o: THREE.Object3D): unknown => {
    const mesh = o as THREE.Mesh;
    const g = mesh.geometry as THREE.BufferGeometry | undefined;
    const im = o as THREE.InstancedMesh;
    return {
      uuid: o.uuid,
      type: o.type,
      matrixWorld: o.matrixWorld.toArray().map((v) => Math.round(v * 1e6) / 1e6),
      visible: o.visible,
      renderOrder: o.renderOrder,
      geometry: g && {
        attributes: Object.fromEntries(
          Object.entries(g.attributes).map(([k, a]) => [k, [a.itemSize, Array.from(a.array as Float32Array)]]),
        ),
        index: g.index ? Array.from(g.index.array) : null,
        drawRange: [g.drawRange.start, g.drawRange.count],
      },
      material: mesh.material && (Array.isArray(mesh.material) ? mesh.material.map(mat) : mat(mesh.material)),
      instances: im.isInstancedMesh ? { count: im.count, m: Array.from(im.instanceMatrix.array) } : undefined,
      children: o.children.map(node),
    };
  };
  return node(root);
}

function discTexture(): THREE.DataTexture {
  const t = new THREE.DataTexture(
    new Uint8Array(4 * 4 * 4).map((_, i) => (i * 37) % 256),
    4,
    4,
  );
  t.needsUpdate = true;
  return t;
}

/** A page scene: a group with a mesh, a points cloud with a texture, instanced boxes and lines. */
function pageScene(): { container: THREE.Group; parts: Record<string, THREE.Object3D> } {
  const container = new THREE.Group();
  const group = new THREE.Group();
  group.name = 'group';
  const tri = new THREE.BufferGeometry();
  tri.setAttribute('position', new THREE.BufferAttribute(new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0]), 3));
  tri.setIndex([0, 1, 2]);
  const mesh = new THREE.Mesh(tri, new THREE.MeshStandardMaterial({ color: 0x336699, roughness: 0.5 }));
  const points = new THREE.Points(
    new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(new Float32Array(6), 3)),
    new THREE.PointsMaterial({ size: 8, map: discTexture(), transparent: true }),
  );
  const inst = new THREE.InstancedMesh(new THREE.BoxGeometry(1, 1, 1), new THREE.MeshBasicMaterial(), 5);
  for (let i = 0; i < 5; i++) inst.setMatrixAt(i, new THREE.Matrix4().makeTranslation(i, 0, 0));
  const lines = new THREE.LineSegments(
    new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(new Float32Array(12), 3)),
    new THREE.LineDashedMaterial({ color: 0xff0000, dashSize: 0.1 }),
  );
  group.add(mesh, points);
  container.add(group, inst, lines);
  return { container, parts: { group, mesh, points, inst, lines } };
}

/** Applies one diff through structuredClone (what postMessage does) and returns the ops. */
function sync(source: MirrorSource, sink: MirrorSink): MirrorOp[] {
  const ops = source.diff();
  sink.apply(structuredClone(ops));
  return ops;
}

function expectMirrored(container: THREE.Group, sink: MirrorSink): void {
  expect(sink.size).toBe(container.children.length);
  for (const root of container.children) expect(snapshot(sink.root(root.uuid)!)).toEqual(snapshot(root));
}

type Mutation = (p: Record<string, THREE.Object3D>, container: THREE.Group) => void;

const mutations: Record<string, Mutation> = {
  move: (p) => p.mesh.position.set(1, 2, 3),
  rotateGroup: (p) => p.group.rotation.set(0.3, 0.2, 0.1),
  hide: (p) => (p.points.visible = !p.points.visible),
  recolour: (p) => ((p.mesh as THREE.Mesh).material as THREE.MeshStandardMaterial).color.setHex(0xffaa00),
  opacity: (p) => (((p.lines as THREE.LineSegments).material as THREE.Material).opacity = 0.25),
  dash: (p) => (((p.lines as THREE.LineSegments).material as THREE.LineDashedMaterial).dashSize = 0.5),
  editInPlace: (p) => {
    const a = (p.lines as THREE.LineSegments).geometry.getAttribute('position') as THREE.BufferAttribute;
    a.setXYZ(1, 4, 5, 6);
    a.needsUpdate = true;
  },
  replaceAttribute: (p) =>
    (p.points as THREE.Points).geometry.setAttribute(
      'position',
      new THREE.BufferAttribute(new Float32Array([1, 1, 1, 2, 2, 2, 3, 3, 3]), 3),
    ),
  addColour: (p) =>
    (p.lines as THREE.LineSegments).geometry.setAttribute(
      'color',
      new THREE.BufferAttribute(new Float32Array(12).fill(0.5), 3),
    ),
  drawRange: (p) => (p.lines as THREE.LineSegments).geometry.setDrawRange(0, 2),
  instances: (p) => {
    const im = p.inst as THREE.InstancedMesh;
    im.setMatrixAt(2, new THREE.Matrix4().makeScale(2, 3, 4));
    im.instanceMatrix.needsUpdate = true;
    im.count = 3;
  },
  addChild: (p) => p.group.add(new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial())),
  needsUpdate: (p) => {
    const m = (p.mesh as THREE.Mesh).material as THREE.MeshStandardMaterial;
    m.transparent = true;
    m.needsUpdate = true;
  },
  removeRoot: (p, c) => c.remove(p.lines),
  addRoot: (_p, c) => c.add(new THREE.Mesh(new THREE.SphereGeometry(1, 6, 4), new THREE.MeshBasicMaterial())),
};

describe('object mirror', () => {
  it('copies a tree and keeps it equal under any sequence of mutations, one diff per frame', () => {
    fc.assert(
      fc.property(
        fc.array(fc.array(fc.constantFrom(...Object.keys(mutations)), { maxLength: 4 }), {
          minLength: 1,
          maxLength: 6,
        }),
        (frames) => {
          const { container, parts } = pageScene();
          const source = new MirrorSource(container);
          const sink = new MirrorSink(new THREE.Group());
          sync(source, sink);
          expectMirrored(container, sink);
          for (const frame of frames) {
            for (const name of frame) mutations[name](parts, container);
            sync(source, sink);
            expectMirrored(container, sink);
          }
        },
      ),
      { numRuns: 60 },
    );
  });

  it('sends nothing for a still scene, and only what changed otherwise', () => {
    const { container, parts } = pageScene();
    const source = new MirrorSource(container);
    const sink = new MirrorSink(new THREE.Group());
    expect(sync(source, sink).map((o) => o.op)).toEqual(['add', 'add', 'add']);
    expect(sync(source, sink)).toEqual([]);
    parts.mesh.position.x = 5;
    const ops = sync(source, sink);
    expect(ops).toHaveLength(1);
    expect(ops[0]).toMatchObject({ op: 'node', uuid: parts.mesh.uuid });
    expect(Object.keys(ops[0]).sort()).toEqual(['matrix', 'op', 'root', 'uuid']);
    expect(sync(source, sink)).toEqual([]);
    container.remove(parts.inst);
    expect(sync(source, sink)).toEqual([{ op: 'remove', root: parts.inst.uuid }]);
    expect(sink.size).toBe(2);
  });

  it('forget() describes every root again (a new renderer)', () => {
    const { container } = pageScene();
    const source = new MirrorSource(container);
    sync(source, new MirrorSink(new THREE.Group()));
    source.forget();
    const fresh = new MirrorSink(new THREE.Group());
    sync(source, fresh);
    expectMirrored(container, fresh);
  });

  it('names what it cannot mirror', () => {
    const g = new THREE.BufferGeometry();
    const buf = new THREE.InterleavedBuffer(new Float32Array(12), 6);
    g.setAttribute('position', new THREE.InterleavedBufferAttribute(buf, 3, 0));
    const m = new THREE.Mesh(g, new THREE.MeshBasicMaterial());
    m.name = 'woven';
    expect(() => assertMirrorable(m)).toThrow(/woven\.position is interleaved/);
    const s = new THREE.Sprite();
    s.name = 'label';
    expect(() => assertMirrorable(s)).toThrow(/"label" is a Sprite/);
    const img = new THREE.Mesh(
      new THREE.BufferGeometry(),
      new THREE.MeshBasicMaterial({ map: new THREE.Texture({ width: 1, height: 1 }) }),
    );
    img.name = 'photo';
    expect(() => assertMirrorable(img)).toThrow(/photo \(map\) is not a DataTexture/);
  });
});
