/**
 * The embed message API, version 1: the shapes of the messages between a host page and an embedded BVH Lab, and
 * the validator of the commands a host sends. Pure (no DOM), so Node tests every malformed kind.
 *
 *   host -> frame  { bvhlab: 1, id?: number | string, command: string, args?: object }
 *   frame -> host  { bvhlab: 1, event: string, id?: number | string, data?: object }
 *
 * Events: ready { version: 1, state }, state { state }, resize { height }, error { message },
 * reply (to a command with an id) { ok: true, result? } or { ok: false, error }.
 * docs/embed.md documents every command and event; these names are the contract.
 */
import { checkPatch, type AppState, type Mode, type StatePatch } from '../app/state';
import type { Strategy } from '../core/types';

export const API_VERSION = 1;

export type CommandId = number | string;

export type Command =
  | { command: 'getState' }
  | { command: 'setState'; patch: StatePatch }
  | { command: 'play' }
  | { command: 'pause' }
  | { command: 'seek'; step: number }
  | { command: 'stepForward' }
  | { command: 'stepBack' }
  | { command: 'castRay'; ray: NonNullable<AppState['ray']> }
  | { command: 'setScene'; scene: string }
  | { command: 'setStrategy'; strategy: Strategy }
  | { command: 'setMode'; mode: Mode }
  | { command: 'loadMesh'; name: string; bytes: ArrayBuffer };

export type CommandName = Command['command'];

/** Every command and the argument names it takes. */
export const COMMANDS: Readonly<Record<CommandName, readonly string[]>> = {
  getState: [],
  setState: [],
  play: [],
  pause: [],
  seek: ['step'],
  stepForward: [],
  stepBack: [],
  castRay: ['origin', 'direction'],
  setScene: ['scene'],
  setStrategy: ['strategy'],
  setMode: ['mode'],
  loadMesh: ['name', 'bytes'],
};

export interface FrameMessage {
  bvhlab: 1;
  event: 'ready' | 'state' | 'resize' | 'error' | 'reply';
  id?: CommandId;
  data?: Record<string, unknown>;
}

/** What to do with a message that arrived: ignore it, answer it with an error, or run it. */
export type Parsed =
  | { kind: 'ignore' }
  | { kind: 'invalid'; id: CommandId | undefined; error: string }
  | { kind: 'command'; id: CommandId | undefined; command: Command };

const isObject = (v: unknown): v is Record<string, unknown> => typeof v === 'object' && v !== null && !Array.isArray(v);

function describe(v: unknown): string {
  if (v === null) return 'null';
  if (Array.isArray(v)) return 'an array';
  if (typeof v === 'string') return JSON.stringify(v.length > 40 ? `${v.slice(0, 40)}…` : v);
  if (typeof v === 'number' || typeof v === 'boolean') return String(v);
  if (v === undefined) return 'nothing';
  return typeof v === 'object' ? 'an object' : `a ${typeof v}`;
}

/** A state field checked as setState would check it, with the command's argument name in the message. */
function field<K extends keyof AppState>(
  command: string,
  arg: string,
  key: K,
  value: unknown,
): { ok: true; value: AppState[K] } | { ok: false; error: string } {
  const { patch, problems } = checkPatch({ [key]: value });
  if (problems.length) return { ok: false, error: `${command}: ${arg}${problems[0].slice(key.length)}` };
  return { ok: true, value: patch[key] as AppState[K] };
}

/**
 * Reads one message event's data. Anything that is not an object with `bvhlab: 1` is ignored (other scripts use
 * postMessage too); a message with `bvhlab: 1` that is not a valid command is answered with the problem, naming
 * the field. Range checks that need the page (a step beyond the timeline, a mode the scene does not offer) are
 * made when the command runs.
 */
export function parseMessage(data: unknown): Parsed {
  if (!isObject(data) || data.bvhlab !== API_VERSION) return { kind: 'ignore' };
  const rawId = data.id;
  const idOk =
    rawId === undefined || (typeof rawId === 'number' && Number.isFinite(rawId)) || typeof rawId === 'string';
  const id = idOk ? (rawId as CommandId | undefined) : undefined;
  const invalid = (error: string): Parsed => ({ kind: 'invalid', id, error });
  if (!idOk) return invalid(`id: expected a number or a string, got ${describe(rawId)}`);
  if ('event' in data && !('command' in data)) return { kind: 'ignore' }; // an event (our own, echoed): not for us
  const name = data.command;
  if (typeof name !== 'string') return invalid(`command: expected a command name, got ${describe(name)}`);
  if (!Object.hasOwn(COMMANDS, name)) {
    return invalid(`command: unknown command "${name.slice(0, 40)}"; known: ${Object.keys(COMMANDS).join(', ')}`);
  }
  const command = name as CommandName;
  const args = data.args === undefined ? {} : data.args;
  if (!isObject(args)) return invalid(`${command}: args: expected an object, got ${describe(args)}`);
  if (command !== 'setState') {
    const allowed = COMMANDS[command];
    for (const k of Object.keys(args)) {
      if (!allowed.includes(k)) {
        return invalid(
          `${command}: unknown argument "${k}"${allowed.length ? ` (takes ${allowed.join(', ')})` : ' (takes none)'}`,
        );
      }
    }
    for (const k of allowed) if (!(k in args)) return invalid(`${command}: missing argument "${k}"`);
  }
  const ok = (c: Command): Parsed => ({ kind: 'command', id, command: c });
  switch (command) {
    case 'getState':
    case 'play':
    case 'pause':
    case 'stepForward':
    case 'stepBack':
      return ok({ command });
    case 'setState': {
      const { patch, problems } = checkPatch(args);
      if (problems.length) return invalid(`setState: ${problems.join('; ')}`);
      if (typeof patch.scene === 'string' && patch.scene.startsWith('file:')) {
        return invalid('setState: scene: a file is opened with loadMesh, not by name');
      }
      return ok({ command, patch });
    }
    case 'seek': {
      const step = args.step;
      if (typeof step !== 'number' || !Number.isInteger(step)) {
        return invalid(`seek: step: expected an integer, got ${describe(step)}`);
      }
      if (step < -1) return invalid(`seek: step: ${step} is out of range (the first step is -1, before any event)`);
      return ok({ command, step });
    }
    case 'castRay': {
      const r = field('castRay', 'ray', 'ray', { origin: args.origin, direction: args.direction });
      if (!r.ok) return invalid(r.error.replace('castRay: ray: ', 'castRay: '));
      return ok({ command, ray: r.value! });
    }
    case 'setScene': {
      const r = field('setScene', 'scene', 'scene', args.scene);
      if (!r.ok) return invalid(r.error);
      if (r.value.startsWith('file:')) return invalid('setScene: scene: a file is opened with loadMesh, not by name');
      return ok({ command, scene: r.value });
    }
    case 'setStrategy': {
      const r = field('setStrategy', 'strategy', 'strategy', args.strategy);
      return r.ok ? ok({ command, strategy: r.value }) : invalid(r.error);
    }
    case 'setMode': {
      const r = field('setMode', 'mode', 'mode', args.mode);
      return r.ok ? ok({ command, mode: r.value }) : invalid(r.error);
    }
    case 'loadMesh': {
      const { name: fileName, bytes } = args;
      if (typeof fileName !== 'string' || fileName.trim() === '' || fileName.length > 255) {
        return invalid(`loadMesh: name: expected a file name (1 to 255 characters), got ${describe(fileName)}`);
      }
      if (!(bytes instanceof ArrayBuffer)) {
        return invalid(`loadMesh: bytes: expected an ArrayBuffer (transferred), got ${describe(bytes)}`);
      }
      return ok({ command, name: fileName, bytes });
    }
  }
}

/** A frame -> host message. */
export function frameMessage(
  event: FrameMessage['event'],
  data?: Record<string, unknown>,
  id?: CommandId,
): FrameMessage {
  const m: FrameMessage = { bvhlab: 1, event };
  if (id !== undefined) m.id = id;
  if (data !== undefined) m.data = data;
  return m;
}
