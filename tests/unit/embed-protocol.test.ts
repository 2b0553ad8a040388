/**
 * The embed API's message validator (src/embed/protocol.ts): what is ignored silently, what is answered with an
 * error naming the field, and what runs. Oracle: the expected message for each malformed kind, written by hand.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { COMMANDS, parseMessage } from '../../src/embed/protocol';

const cmd = (command: unknown, args?: unknown, id: unknown = 7) => ({ bvhlab: 1, id, command, args });

describe('parseMessage', () => {
  it('ignores anything that is not an object with bvhlab: 1', () => {
    for (const m of [
      null,
      undefined,
      1,
      'play',
      [],
      [1],
      { command: 'play' },
      { bvhlab: 2, command: 'play' },
      { bvhlab: '1', command: 'play' },
    ]) {
      expect(parseMessage(m)).toEqual({ kind: 'ignore' });
    }
    // Our own events, were they echoed back, are not commands.
    expect(parseMessage({ bvhlab: 1, event: 'ready', data: {} })).toEqual({ kind: 'ignore' });
  });

  it('never throws on random input, and only bvhlab: 1 objects are answered', () => {
    fc.assert(
      fc.property(fc.anything(), (data) => {
        const r = parseMessage(data);
        const tagged = typeof data === 'object' && data !== null && (data as { bvhlab?: unknown }).bvhlab === 1;
        if (!tagged) expect(r.kind).toBe('ignore');
      }),
      { numRuns: 500 },
    );
    fc.assert(
      fc.property(fc.string(), fc.anything(), (name, args) => {
        const r = parseMessage({ bvhlab: 1, id: 1, command: name, args });
        expect(['invalid', 'command']).toContain(r.kind);
      }),
      { numRuns: 500 },
    );
  });

  const bad: [string, unknown, string][] = [
    ['bad id', { bvhlab: 1, id: { x: 1 }, command: 'play' }, 'id: expected a number or a string, got an object'],
    ['NaN id', { bvhlab: 1, id: NaN, command: 'play' }, 'id: expected a number or a string, got NaN'],
    ['no command', { bvhlab: 1, id: 7 }, 'command: expected a command name, got nothing'],
    ['command not a string', cmd(5), 'command: expected a command name, got 5'],
    ['unknown command', cmd('fly'), 'command: unknown command "fly"; known: getState, setState'],
    ['args not an object', cmd('seek', [5]), 'seek: args: expected an object, got an array'],
    ['unknown argument', cmd('play', { fast: true }), 'play: unknown argument "fast" (takes none)'],
    ['missing argument', cmd('seek', {}), 'seek: missing argument "step"'],
    ['step not an integer', cmd('seek', { step: 2.5 }), 'seek: step: expected an integer, got 2.5'],
    ['step a string', cmd('seek', { step: '3' }), 'seek: step: expected an integer, got "3"'],
    ['step below -1', cmd('seek', { step: -4 }), 'seek: step: -4 is out of range'],
    [
      'ray origin short',
      cmd('castRay', { origin: [0, 0], direction: [1, 0, 0] }),
      'castRay: origin: expected 3 numbers, got 2',
    ],
    [
      'ray direction NaN',
      cmd('castRay', { origin: [0, 0, 0], direction: [1, NaN, 0] }),
      'castRay: direction: number 2 is not a finite number',
    ],
    [
      'ray direction zero',
      cmd('castRay', { origin: [0, 0, 0], direction: [0, 0, 0] }),
      'castRay: the direction must not be zero',
    ],
    ['unknown scene', cmd('setScene', { scene: 'moon' }), 'setScene: scene: unknown scene "moon"; known scenes: bunny'],
    ['scene not a string', cmd('setScene', { scene: 3 }), 'setScene: scene: expected a scene id, got 3'],
    ['file scene by name', cmd('setScene', { scene: 'file:x.obj' }), 'setScene: scene: a file is opened with loadMesh'],
    ['unknown strategy', cmd('setStrategy', { strategy: 'best' }), 'setStrategy: strategy: expected one of sah-binned'],
    ['unknown mode', cmd('setMode', { mode: 'dance' }), 'setMode: mode: expected one of ray, build, heatmap'],
    ['setState bad field', cmd('setState', { step: -9, strategy: 'median' }), 'setState: step: -9 is out of range'],
    ['setState unknown field', cmd('setState', { zoom: 2 }), 'setState: zoom: unknown state field'],
    [
      'setState file scene',
      cmd('setState', { scene: 'file:a.obj' }),
      'setState: scene: a file is opened with loadMesh',
    ],
    [
      'loadMesh no name',
      cmd('loadMesh', { name: '', bytes: new ArrayBuffer(4) }),
      'loadMesh: name: expected a file name',
    ],
    [
      'loadMesh bytes not a buffer',
      cmd('loadMesh', { name: 'a.obj', bytes: [1, 2] }),
      'loadMesh: bytes: expected an ArrayBuffer (transferred), got an array',
    ],
    [
      'loadMesh typed array',
      cmd('loadMesh', { name: 'a.obj', bytes: new Uint8Array(4) }),
      'loadMesh: bytes: expected an ArrayBuffer',
    ],
  ];

  it.each(bad)('%s gets an ok:false reply naming the problem', (_, message, error) => {
    const r = parseMessage(message);
    expect(r.kind).toBe('invalid');
    if (r.kind !== 'invalid') return;
    expect(r.error.startsWith(error)).toBe(true);
    const id = (message as { id?: unknown }).id;
    expect(r.id).toBe(typeof id === 'number' && Number.isFinite(id) ? id : typeof id === 'string' ? id : undefined);
  });

  it('accepts every command in its valid form', () => {
    const valid: Record<keyof typeof COMMANDS, unknown> = {
      getState: undefined,
      setState: { strategy: 'median', ray: { origin: [0, 0, 5], direction: [0, 0, -1] }, step: 3 },
      play: {},
      pause: undefined,
      seek: { step: -1 },
      stepForward: undefined,
      stepBack: undefined,
      castRay: { origin: [0, 1, 5], direction: [0, 0, -1] },
      setScene: { scene: 'dragon-11k' },
      setStrategy: { strategy: 'lbvh' },
      setMode: { mode: 'build' },
      loadMesh: { name: 'a.obj', bytes: new ArrayBuffer(8) },
    };
    for (const [name, args] of Object.entries(valid)) {
      const r = parseMessage({ bvhlab: 1, id: 'x', command: name, args });
      expect(r, name).toMatchObject({ kind: 'command', id: 'x', command: { command: name } });
    }
    expect(parseMessage(cmd('setState', { strategy: 'median' }))).toMatchObject({
      command: { command: 'setState', patch: { strategy: 'median' } },
    });
    expect(parseMessage(cmd('castRay', { origin: [0, 1, 5], direction: [0, 0, -1] }))).toMatchObject({
      command: { ray: { origin: [0, 1, 5], direction: [0, 0, -1] } },
    });
    // A command without an id is valid too (it just gets no reply).
    expect(parseMessage({ bvhlab: 1, command: 'play' })).toEqual({
      kind: 'command',
      id: undefined,
      command: { command: 'play' },
    });
  });
});
