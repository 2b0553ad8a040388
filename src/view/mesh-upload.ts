/**
 * A big mesh's GPU buffers uploaded a slice per frame, so no single task of the page blocks on a 20 MB upload (the
 * 871k dragon: positions 5 MB, normals 5 MB, indices 10 MB; one three.js upload of them all took about 0.4 s on the
 * main thread). The buffers are allocated at full size once (bufferData with a size, no data), then filled with
 * bufferSubData, at most `budget` bytes per step; three.js draws from them through GLBufferAttribute.
 *
 * Order: positions, normals, then the indices (drawableIndices tells how many triangles could be drawn; the view
 * draws the mesh once all is up, see SceneView.feedGpu). Raw WebGL calls change bindings behind three.js's back;
 * resetState() tells it so.
 */
import * as THREE from 'three';

/** Bytes uploaded per step (one step per frame): about 10 ms of copying on the machines measured. */
export const UPLOAD_BYTES_PER_FRAME = 2 * 1024 * 1024;

interface Pending {
  target: number;
  buffer: WebGLBuffer;
  data: Float32Array | Uint32Array;
  /** Next element to upload. */
  at: number;
}

export class MeshUpload {
  readonly position: THREE.GLBufferAttribute;
  readonly normal: THREE.GLBufferAttribute;
  readonly index: THREE.GLBufferAttribute;
  private readonly queue: Pending[];
  private readonly indexCount: number;
  private readonly elementTarget: number;

  constructor(
    private readonly renderer: THREE.WebGLRenderer,
    positions: Float32Array,
    normals: Float32Array,
    indices: Uint32Array,
  ) {
    const gl = renderer.getContext() as WebGL2RenderingContext;
    const make = (target: number, data: Float32Array | Uint32Array): Pending => {
      const buffer = gl.createBuffer();
      if (!buffer) throw new Error('WebGL could not create a buffer (context lost?)');
      gl.bindVertexArray(null);
      gl.bindBuffer(target, buffer);
      gl.bufferData(target, Math.max(4, data.byteLength), gl.STATIC_DRAW);
      return { target, buffer, data, at: 0 };
    };
    const p = make(gl.ARRAY_BUFFER, positions);
    const n = make(gl.ARRAY_BUFFER, normals);
    const i = make(gl.ELEMENT_ARRAY_BUFFER, indices);
    renderer.resetState();
    this.queue = [p, n, i];
    this.indexCount = indices.length;
    this.elementTarget = gl.ELEMENT_ARRAY_BUFFER;
    this.position = new THREE.GLBufferAttribute(p.buffer, gl.FLOAT, 3, 4, positions.length / 3);
    this.normal = new THREE.GLBufferAttribute(n.buffer, gl.FLOAT, 3, 4, normals.length / 3);
    this.index = new THREE.GLBufferAttribute(i.buffer, gl.UNSIGNED_INT, 1, 4, indices.length);
  }

  /** Uploads up to `budget` bytes; returns true while something is left. */
  step(budget = UPLOAD_BYTES_PER_FRAME): boolean {
    const gl = this.renderer.getContext() as WebGL2RenderingContext;
    let left = budget;
    let touched = false;
    while (left > 0 && this.queue.length > 0) {
      const job = this.queue[0];
      const count = Math.min(job.data.length - job.at, Math.max(1, Math.floor(left / 4)));
      if (!touched) gl.bindVertexArray(null);
      touched = true;
      gl.bindBuffer(job.target, job.buffer);
      gl.bufferSubData(job.target, job.at * 4, job.data, job.at, count);
      job.at += count;
      left -= count * 4;
      if (job.at >= job.data.length) this.queue.shift();
    }
    if (touched) this.renderer.resetState();
    return this.queue.length > 0;
  }

  /** True once positions and normals are up: the mesh can be drawn (with `drawableIndices` of its indices). */
  get verticesReady(): boolean {
    return this.queue.length === 0 || this.queue[0].target === this.elementTarget;
  }

  /** Indices uploaded so far, whole triangles only. */
  get drawableIndices(): number {
    if (this.queue.length === 0) return this.indexCount;
    if (!this.verticesReady) return 0;
    return this.queue[0].at - (this.queue[0].at % 3);
  }

  /**
   * Frees the buffers of an upload abandoned before it finished (three.js frees them with the geometry only once it
   * has drawn from them; deleting a deleted WebGL buffer is a no-op, so both may happen).
   */
  dispose(): void {
    const gl = this.renderer.getContext();
    for (const a of [this.position, this.normal, this.index]) gl.deleteBuffer(a.buffer);
    this.queue.length = 0;
  }

  get done(): boolean {
    return this.queue.length === 0;
  }
}
