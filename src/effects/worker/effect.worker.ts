/** The effect worker entry (spawned only when a scene declares a moving effect): wires the global to host.ts. */
import { createEffectHost } from './host';
import type { ToEffectWorker } from './protocol';

const scope = self as unknown as Worker;
const host = createEffectHost((msg, transfer) => scope.postMessage(msg, transfer));
scope.onmessage = (e: MessageEvent<ToEffectWorker>) => void host.handle(e.data);
