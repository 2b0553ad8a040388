/**
 * The three.js view: the mesh, lit, and its BVH boxes. Renders on demand only: a frame is drawn
 * when something changed (camera, settings, data), never in a continuous loop.
 */
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import type { BoxSet } from '../worker/protocol';
import { BoxLines } from './box-lines';
import { BACKGROUND, MESH_COLOR } from './palette';

export interface SceneData {
  positions: Float32Array;
  indices: Uint32Array;
  boxes: BoxSet;
  camera: { direction: [number, number, number]; up: [number, number, number] };
}

export class SceneView {
  readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
  private readonly controls: OrbitControls;
  private mesh: THREE.Mesh | null = null;
  private boxes: BoxLines | null = null;
  private frameRequested = false;
  private resizeObserver: ResizeObserver;
  /** Frames drawn so far (tests read it to prove that a still scene draws nothing). */
  renderCount = 0;

  constructor(private readonly container: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(BACKGROUND, 1);
    this.renderer.domElement.setAttribute('data-testid', 'view-canvas');
    this.renderer.domElement.setAttribute('aria-label', 'BVH view: the mesh and its bounding boxes');
    this.renderer.domElement.setAttribute('role', 'img');
    container.appendChild(this.renderer.domElement);

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x303040, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(1, 2, 1.5);
    this.camera.add(sun);
    this.scene.add(this.camera);

    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.requestRender());

    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.resize();
  }

  setData(data: SceneData): void {
    this.clear();
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(data.positions, 3));
    geometry.setIndex(new THREE.BufferAttribute(data.indices, 1));
    geometry.computeVertexNormals();
    geometry.computeBoundingSphere();
    const material = new THREE.MeshStandardMaterial({
      color: MESH_COLOR,
      roughness: 0.75,
      metalness: 0,
      side: THREE.DoubleSide,
      polygonOffset: true,
      polygonOffsetFactor: 1,
      polygonOffsetUnits: 1,
    });
    this.mesh = new THREE.Mesh(geometry, material);
    this.scene.add(this.mesh);
    this.boxes = new BoxLines(data.boxes);
    this.scene.add(this.boxes.object);
    this.frame(geometry.boundingSphere ?? new THREE.Sphere(), data.camera);
    this.requestRender();
  }

  /** Deepest box level of the current tree (-1 when there is none). */
  get maxDepth(): number {
    return this.boxes ? this.boxes.maxDepth : -1;
  }

  setDepthRange(min: number, max: number): void {
    this.boxes?.setDepthRange(min, max);
    this.requestRender();
  }

  visibleBoxCount(): number {
    return this.boxes ? this.boxes.visibleCount() : 0;
  }

  private frame(sphere: THREE.Sphere, cam: SceneData['camera']): void {
    const dir = new THREE.Vector3(...cam.direction).normalize();
    const dist = ((sphere.radius || 1) / Math.sin(THREE.MathUtils.degToRad(this.camera.fov / 2))) * 1.05;
    this.camera.up.set(...cam.up);
    this.camera.position.copy(sphere.center).addScaledVector(dir, dist);
    this.camera.near = dist / 100;
    this.camera.far = dist * 10;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(sphere.center);
    this.controls.update();
  }

  private resize(): void {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.renderer.domElement.style.width = '100%';
    this.renderer.domElement.style.height = '100%';
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  /** Asks for one frame; several requests before the next animation frame draw once. */
  requestRender(): void {
    if (this.frameRequested) return;
    this.frameRequested = true;
    requestAnimationFrame(() => {
      this.frameRequested = false;
      this.render();
    });
  }

  /** Draws now (used by requestRender, and by tests that read pixels in the same task). */
  render(): void {
    this.renderer.render(this.scene, this.camera);
    this.renderCount++;
  }

  private clear(): void {
    if (this.mesh) {
      this.scene.remove(this.mesh);
      this.mesh.geometry.dispose();
      (this.mesh.material as THREE.Material).dispose();
      this.mesh = null;
    }
    if (this.boxes) {
      this.scene.remove(this.boxes.object);
      this.boxes.dispose();
      this.boxes = null;
    }
  }

  dispose(): void {
    this.clear();
    this.resizeObserver.disconnect();
    this.controls.dispose();
    this.renderer.dispose();
  }
}
