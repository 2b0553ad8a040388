/**
 * The effect worker's logic, independent of the worker global so tests drive it in-process: starts the simulation
 * a run names (importing its code on first use), forwards params, and answers each step with the frame's data,
 * transferring its buffers. Messages are handled in order (a step waits for the start before it).
 */
import type { EffectSimulation } from '../types';
import type { FromEffectWorker, ToEffectWorker } from './protocol';
import { SIMULATIONS } from './simulations';

type Post = (msg: FromEffectWorker, transfer: Transferable[]) => void;

export function createEffectHost(post: Post): { handle(msg: ToEffectWorker): Promise<void> } {
  let run = -1;
  let sim: EffectSimulation | null = null;
  let chain: Promise<void> = Promise.resolve();
  const fail = (r: number, frame: number, e: unknown) =>
    post({ type: 'error', run: r, frame, message: e instanceof Error ? e.message : String(e) }, []);

  async function apply(msg: ToEffectWorker): Promise<void> {
    if (msg.type === 'start') {
      run = msg.run;
      sim = null;
      const load = SIMULATIONS[msg.simulation];
      if (!load) return fail(msg.run, -1, new Error(`unknown effect simulation "${msg.simulation}"`));
      try {
        const made = (await load())();
        await made.start(msg.scene);
        if (run !== msg.run) return;
        sim = made;
        post({ type: 'started', run: msg.run }, []);
      } catch (e) {
        fail(msg.run, -1, e);
      }
      return;
    }
    if (msg.run !== run || sim === null) return;
    if (msg.type === 'params') sim.setParams(msg.params);
    else if (msg.type === 'stop') {
      sim = null;
      run = -1;
    } else if (msg.type === 'record') {
      const t0 = performance.now();
      try {
        if (!sim.record) throw new Error('this effect records no query');
        const { data, transfer } = sim.record(msg.frame);
        post({ type: 'recorded', run, frame: msg.frame, data, ms: performance.now() - t0 }, transfer);
      } catch (e) {
        fail(run, msg.frame, e);
      }
    } else {
      const t0 = performance.now();
      try {
        const { data, transfer } = sim.step(msg.frame);
        post({ type: 'frame', run, frame: msg.frame, data, ms: performance.now() - t0 }, transfer);
      } catch (e) {
        fail(run, msg.frame, e);
      }
    }
  }

  return {
    handle(msg) {
      chain = chain.then(() => apply(msg));
      return chain;
    },
  };
}
