/**
 * The check the page makes on every cast ray: the fast query (the scene's ray engine: WASM for a WASM scene) and
 * the recorded TypeScript traversal must give the same answer, the same hit distance and the same counts. Pure
 * function of the worker's reply (no DOM); the trace panel shows its sentence, as a warning when they differ.
 */
import type { EngineName, RayResult } from '../worker/protocol';
import { formatT } from './narrate';

export interface Agreement {
  agree: boolean;
  text: string;
}

const CORE = { ts: 'TypeScript', wasm: 'WASM' } as const;

function answer(r: RayResult, anyHit: boolean): string {
  if (anyHit) return r.hit ? 'blocked' : 'not blocked';
  return r.hit ? `triangle ${r.prim} at t = ${formatT(r.t)}` : 'no hit';
}

/** Field by field: the answer (any-hit: only whether something is hit), then the three counters. */
function differences(recorded: RayResult, fast: RayResult, anyHit: boolean): string[] {
  const keys: (keyof RayResult)[] = anyHit
    ? ['hit', 'boxTests', 'triangleTests', 'nodesVisited']
    : ['hit', 'prim', 't', 'u', 'v', 'boxTests', 'triangleTests', 'nodesVisited'];
  return keys.filter((k) => !Object.is(recorded[k], fast[k])).map((k) => `${k} ${fast[k]} vs ${recorded[k]}`);
}

/**
 * `variant` names a teaching variant the recording ran with ("far child first"): the fast query runs the real
 * traversal, so only the answer must agree, and the counts are set side by side as what the mistake costs. A
 * `lossy` variant (unpadded boxes) is allowed to lose the fast query's hit, and says so.
 */
export function agreementOf(
  recorded: RayResult,
  fast: RayResult,
  fastEngine: EngineName,
  anyHit = false,
  variant: string | null = null,
  lossy = false,
): Agreement {
  if (variant !== null) return variantAgreement(recorded, fast, fastEngine, anyHit, variant, lossy);
  const diff = differences(recorded, fast, anyHit);
  const who = fastEngine === 'wasm' ? 'Both cores agree' : 'The fast TypeScript query and the recorded traversal agree';
  if (diff.length === 0) {
    const what = anyHit ? answer(fast, true) : fast.hit ? answer(fast, false) : 'the ray hits nothing';
    return {
      agree: true,
      text: `${who}: ${what}, after the same ${fast.boxTests} box and ${fast.triangleTests} triangle tests.`,
    };
  }
  return {
    agree: false,
    text: `Warning: the ${CORE[fastEngine]} query and the recorded TypeScript traversal disagree: ${CORE[fastEngine]} says ${answer(fast, anyHit)}, the recording ${answer(recorded, anyHit)} (${diff.join(', ')}).`,
  };
}

function variantAgreement(
  recorded: RayResult,
  fast: RayResult,
  fastEngine: EngineName,
  anyHit: boolean,
  variant: string,
  lossy: boolean,
): Agreement {
  const diff = differences(recorded, fast, anyHit).filter((d) => !/^(boxTests|triangleTests|nodesVisited) /.test(d));
  // A lossy variant (unpadded boxes) may lose the hit (none, a farther one, or the other triangle of an edge at the
  // same t) but never find a nearer one.
  if (diff.length > 0 && lossy && !anyHit && fast.hit && (!recorded.hit || recorded.t >= fast.t)) {
    return {
      agree: true,
      text: `Recorded with ${variant}: ${recorded.hit ? answer(recorded, false) : 'no hit'} after ${recorded.boxTests} box and ${recorded.triangleTests} triangle tests; the ${CORE[fastEngine]} query, with padded boxes, finds ${answer(fast, false)}: the hit this variant lost.`,
    };
  }
  if (diff.length > 0) {
    return {
      agree: false,
      text: `Warning: the recorded traversal (${variant}) and the ${CORE[fastEngine]} query disagree: the recording says ${answer(recorded, anyHit)}, ${CORE[fastEngine]} ${answer(fast, anyHit)} (${diff.join(', ')}).`,
    };
  }
  const what = anyHit ? answer(fast, true) : fast.hit ? answer(fast, false) : 'the ray hits nothing';
  return {
    agree: true,
    text: `Recorded with ${variant}: the same answer (${what}) after ${recorded.boxTests} box and ${recorded.triangleTests} triangle tests; the ${CORE[fastEngine]} query, near child first with pruning, needed ${fast.boxTests} and ${fast.triangleTests}.`,
  };
}
