/**
 * The BVH worker entry: wires the worker global to the runtime (runtime.ts), which loads scenes, builds trees and
 * records builds and rays off the main thread. Buffers are transferred, never copied (protocol.ts).
 */
import { loadMeshFromFile, loadSceneMesh } from '../scenes/load';
import type { ToWorker } from './protocol';
import { createRuntime } from './runtime';

const scope = self as unknown as Worker;

const runtime = createRuntime((msg, transfer) => scope.postMessage(msg, transfer), { loadSceneMesh, loadMeshFromFile });

scope.onmessage = (e: MessageEvent<ToWorker>) => runtime.handle(e.data);
