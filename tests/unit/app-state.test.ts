/**
 * The app state and its URL codec (src/app/state.ts): random valid states survive state -> URL -> state exactly;
 * random query strings never throw; each bad parameter is reported by name, keeps its default, and leaves the
 * other parameters applied; the store notifies once per change. Oracles: the generated state itself, and
 * hand-written expectations for each field's bad values.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import {
  applyPatch,
  checkPatch,
  defaultState,
  ENGINES,
  HEAT_METRICS,
  knownModes,
  MAX_DEPTH,
  MAX_MOTION_FRAME,
  MOTION_POLICIES,
  paramOf,
  sceneBuildDefaults,
  StateStore,
  stateFromSearch,
  stateToSearch,
  STRATEGIES,
  TRIANGLE_TESTS,
  withoutCoincidentFallback,
  type AppState,
  type Vec3,
} from '../../src/app/state';
import { SCENES } from '../../src/scenes/registry';

const zeroless = (x: number) => (x === 0 ? 0 : x);
const finite = fc.double({ noNaN: true, noDefaultInfinity: true }).map(zeroless);
const vec3 = fc.tuple(finite, finite, finite) as fc.Arbitrary<Vec3>;
const nonZeroVec3 = vec3.filter((v) => v.some((x) => x !== 0));

const depthArb = fc
  .tuple(fc.integer({ min: 0, max: MAX_DEPTH }), fc.integer({ min: 0, max: MAX_DEPTH }))
  .map(([a, b]) => [Math.min(a, b), Math.max(a, b)] as [number, number]);

const stateArb: fc.Arbitrary<AppState> = fc.record({
  scene: fc.constantFrom(...SCENES.map((s) => s.id), 'torus-knot-2k', 'teapot-250k'),
  engine: fc.constantFrom(...ENGINES),
  strategy: fc.constantFrom(...STRATEGIES),
  bins: fc.integer({ min: 2, max: 256 }),
  leafSize: fc.integer({ min: 1, max: 64 }),
  triangle: fc.constantFrom(...TRIANGLE_TESTS),
  mode: fc.constantFrom(...knownModes()),
  ray: fc.option(fc.record({ origin: vec3, direction: nonZeroVec3 }), { nil: null }),
  step: fc.integer({ min: -1, max: 1_000_000 }),
  depth: depthArb,
  leavesOnly: fc.boolean(),
  touchedOnly: fc.boolean(),
  heatMetric: fc.constantFrom(...HEAT_METRICS),
  camera: fc.option(
    fc.record({ position: vec3, target: vec3 }).filter((c) => c.position.some((x, i) => x !== c.target[i])),
    { nil: null },
  ),
  selected: fc.integer({ min: -1, max: 1_000_000 }),
  highlight: fc.array(
    fc.record({
      node: fc.integer({ min: 0, max: 1_000_000 }),
      label: fc.string({ maxLength: 60 }).filter((t) => !/[;\n]/.test(t)),
    }),
    { maxLength: 4 },
  ),
  farFirst: fc.boolean(),
  noClosestHitPruning: fc.boolean(),
  unpaddedBoxes: fc.boolean(),
  coincidentFallback: fc.boolean(),
  // A lesson link carries only the lesson and its step (the step's data is the rest): tested on its own below.
  lesson: fc.constant(null),
  lessonStep: fc.constant(0),
  motionPolicy: fc.constantFrom(...MOTION_POLICIES),
  // Any double in range survives the URL round trip (String() writes the shortest exact form).
  motionThreshold: fc.double({ min: 1.01, max: 3, noNaN: true }),
  motionPlaying: fc.boolean(),
  motionFrame: fc.integer({ min: 0, max: MAX_MOTION_FRAME }),
  probe: fc.option(vec3, { nil: null }),
});

describe('URL <-> state round trip', () => {
  it('every valid state survives stateToSearch then stateFromSearch exactly, with no problems', () => {
    fc.assert(
      fc.property(stateArb, (s) => {
        const search = stateToSearch(s);
        const back = stateFromSearch(search);
        expect(back.problems).toEqual([]);
        expect(back.state).toEqual(s);
      }),
      { numRuns: 400 },
    );
  });

  it('the default view of a scene is just its scene parameter', () => {
    expect(stateToSearch(defaultState('bunny'))).toBe('?scene=bunny');
    expect(stateToSearch(defaultState('torus-knot-1k'))).toBe('?scene=torus-knot-1k');
    expect(stateToSearch(defaultState('torus-knot-2k'))).toBe('?scene=torus-knot&triangles=2000');
  });

  it('reads a hand-written link field by field', () => {
    const { state, problems } = stateFromSearch(
      '?scene=bunny&strategy=median&mode=ray&ray=-1,2.5,3,0,0,-1&step=14&cam=0,0,30,0,1,0&depth=1,4&node=7&leaves=1',
    );
    expect(problems).toEqual([]);
    expect(state.strategy).toBe('median');
    expect(state.ray).toEqual({ origin: [-1, 2.5, 3], direction: [0, 0, -1] });
    expect(state.step).toBe(14);
    expect(state.camera).toEqual({ position: [0, 0, 30], target: [0, 1, 0] });
    expect(state.depth).toEqual([1, 4]);
    expect(state.selected).toBe(7);
    expect(state.leavesOnly).toBe(true);
  });

  it('a scene without a strategy gets the scene’s own build settings', () => {
    for (const scene of SCENES) {
      const { state } = stateFromSearch(`?scene=${scene.id}`);
      expect(state.strategy).toBe(scene.build.strategy);
      expect(state.leafSize).toBe(scene.build.maxLeafSize ?? 4);
    }
  });

  it('page options (embed, controls, autoplay, origin) are not state and not problems, and are kept', () => {
    const r = stateFromSearch('?scene=bunny&embed=1&controls=0&autoplay=1&origin=https://a.example');
    expect(r.problems).toEqual([]);
    expect(stateToSearch(r.state, '?embed=1&controls=0&origin=https://a.example&junk=2')).toBe(
      '?scene=bunny&embed=1&controls=0&origin=https%3A%2F%2Fa.example',
    );
  });
});

describe('lesson links', () => {
  it('?lesson=<id>&step=<n> is the whole link of a lesson step, and reads back as that lesson and step', () => {
    fc.assert(
      fc.property(
        stateArb,
        fc.stringMatching(/^[a-z0-9][a-z0-9-]{0,20}$/),
        fc.integer({ min: 0, max: 9999 }),
        (s, id, n) => {
          const search = stateToSearch({ ...s, lesson: id, lessonStep: n });
          expect(search).toBe(`?lesson=${id}&step=${n}`);
          const back = stateFromSearch(search);
          expect(back.problems).toEqual([]);
          expect(back.state.lesson).toBe(id);
          expect(back.state.lessonStep).toBe(n);
        },
      ),
      { numRuns: 100 },
    );
  });

  it('names a bad step and the parameters a lesson link ignores; keeps page options', () => {
    const r = stateFromSearch('?lesson=slab-test&step=x&scene=bunny&embed=1');
    expect(r.state.lesson).toBe('slab-test');
    expect(r.state.lessonStep).toBe(0);
    expect(r.problems.join('\n')).toMatch(/step: expected an integer/);
    expect(r.problems.join('\n')).toMatch(/scene: a lesson link sets the whole state/);
    expect(stateToSearch(r.state, '?embed=1')).toBe('?lesson=slab-test&step=0&embed=1');
  });
});

describe('bad parameters', () => {
  it('random query strings never throw and always give a valid state', () => {
    const keys = fc.constantFrom('scene', 'ray', 'step', 'cam', 'depth', 'mode', 'strategy', 'bins', 'leaf', 'x', '');
    const pair = fc.tuple(fc.oneof(keys, fc.string()), fc.string()).map(([k, v]) => `${k}=${v}`);
    fc.assert(
      fc.property(
        fc.oneof(
          fc.string(),
          fc.array(pair).map((p) => `?${p.join('&')}`),
        ),
        (search) => {
          const r = stateFromSearch(search);
          expect(checkPatch(r.state).problems).toEqual([]);
          expect(Array.isArray(r.problems)).toBe(true);
        },
      ),
      { numRuns: 500 },
    );
  });

  // Per parameter: bad values and the start of the message each must give.
  const cases: [param: string, value: string, message: string][] = [
    ['ray', '1,2,3,4,5', 'ray: expected 6 numbers, got 5'],
    ['ray', '1,2,3,0,0,0', 'ray: the direction must not be zero'],
    ['ray', '1,2,x,0,0,1', 'ray: number 3 is not a finite number'],
    ['ray', '1,2,3,0,0,Infinity', 'ray: number 6 is not a finite number'],
    ['cam', '1,2,3', 'cam: expected 6 numbers, got 3'],
    ['cam', '1,2,3,1,2,3', 'cam: the position must differ from the target'],
    ['step', 'abc', 'step: expected an integer, got "abc"'],
    ['step', '-5', 'step: -5 is out of range'],
    ['step', '2.5', 'step: expected an integer, got 2.5'],
    ['depth', '4,1', 'depth: expected 0 <= from <= to'],
    ['depth', '1', 'depth: expected 2 numbers, got 1'],
    ['depth', '0,99', 'depth: expected 0 <= from <= to'],
    ['mode', 'dance', 'mode: expected one of'],
    ['strategy', 'best', 'strategy: expected one of sah-binned, sah-sweep, median, lbvh'],
    ['engine', 'gpu', 'engine: expected one of auto, ts, wasm'],
    ['bins', '1', 'bins: 1 is out of range 2..256'],
    ['leaf', '0', 'leaf: 0 is out of range 1..64'],
    ['triangle', 'fast', 'triangle: expected one of watertight, moller'],
    ['leaves', 'maybe', 'leaves: expected true or false'],
    ['touched', '2', 'touched: expected true or false'],
    ['metric', 'time', 'metric: expected one of boxTests, triangleTests'],
    ['node', '-2', 'node: -2 is out of range'],
    ['lesson', 'Bad Id!', 'lesson: expected a lesson id'],
    ['lstep', '-1', 'lstep: -1 is out of range'],
    ['zoom', '3', 'zoom: unknown parameter, ignored'],
  ];

  it.each(cases)('%s=%s is reported by name, keeps its default, and the rest of the URL applies', (p, v, message) => {
    const others = p === 'mode' ? 'leaf=8' : p === 'leaf' ? 'mode=build' : 'mode=build&leaf=8';
    const r = stateFromSearch(`?scene=dragon-11k&${others}&${p}=${encodeURIComponent(v)}`);
    const mine = r.problems.filter((m) => m.startsWith(`${p}:`));
    expect(mine).toHaveLength(1);
    expect(mine[0].startsWith(message)).toBe(true);
    const d = defaultState('dragon-11k');
    expect(r.state.scene).toBe('dragon-11k');
    if (p !== 'mode') expect(r.state.mode).toBe('build');
    if (p !== 'leaf') expect(r.state.leafSize).toBe(8);
    {
      const key = (Object.keys(d) as (keyof AppState)[]).find((k) => paramOf(k) === p);
      if (key) expect(r.state[key]).toEqual(d[key]);
      else expect(p).toBe('zoom');
    }
  });

  it('an unknown scene is reported and the default scene shown; the other fields still apply', () => {
    const r = stateFromSearch('?scene=nope&mode=build');
    expect(r.problems[0]).toMatch(/^scene: Unknown scene "nope"/);
    expect(r.state.scene).toBe('bunny');
    expect(r.state.mode).toBe('build');
  });

  it('a scene without rays opens in build mode, and a switch to it leaves a mode it does not offer', () => {
    expect(stateFromSearch('?scene=centroid-fan').state.mode).toBe('build');
    expect(stateToSearch(defaultState('centroid-fan'))).toBe('?scene=centroid-fan');
    expect(applyPatch(defaultState('bunny'), { scene: 'centroid-fan' }).mode).toBe('build');
    expect(applyPatch({ ...defaultState('centroid-fan') }, { scene: 'bunny' }).mode).toBe('build');
  });

  it('a file scene cannot be reopened from a link, and says so', () => {
    const r = stateFromSearch('?scene=file:mine.obj');
    expect(r.problems[0]).toMatch(/^scene: "mine.obj" was a file/);
    expect(r.state.scene).toBe('bunny');
  });

  it('checkPatch reports each malformed JSON field and keeps the good ones', () => {
    const r = checkPatch({ strategy: 'median', ray: { origin: [0, 0], direction: [1, 0, 0] }, step: '3', foo: 1 });
    expect(r.patch).toEqual({ strategy: 'median' });
    expect(r.problems).toEqual([
      'ray: origin: expected 3 numbers, got 2',
      'step: expected an integer, got "3"',
      expect.stringMatching(/^foo: unknown state field/),
    ]);
    expect(checkPatch(5).problems[0]).toBe('state: expected an object of state fields, got 5');
    expect(checkPatch({ scene: 'nope' }).problems[0]).toMatch(/^scene: unknown scene "nope"; known scenes: bunny/);
  });
});

describe('StateStore', () => {
  it('notifies once per change, with the previous state, and not for a patch that changes nothing', () => {
    const store = new StateStore();
    const seen: [number, number][] = [];
    store.subscribe((s, prev) => seen.push([s.step, prev.step]));
    store.set({ step: 4 });
    store.set({ step: 4 });
    store.set({ leavesOnly: false });
    store.set({ step: 5 });
    expect(seen).toEqual([
      [4, -1],
      [5, 4],
    ]);
  });

  it('a set() from inside a listener is notified after the current round, in order', () => {
    const store = new StateStore();
    const a: number[] = [];
    const b: number[] = [];
    store.subscribe((s) => {
      a.push(s.step);
      if (s.step === 1) store.set({ step: 2 });
    });
    store.subscribe((s) => b.push(s.step));
    store.set({ step: 1 });
    expect(a).toEqual([1, 2]);
    expect(b).toEqual([1, 2]);
    expect(store.get().step).toBe(2);
  });

  it('highlights: read from the URL with labels or bare ids, bad ones reported by field; dropped with the tree', () => {
    const r = stateFromSearch('?scene=bunny&hl=0:root box;5');
    expect(r.problems).toEqual([]);
    expect(r.state.highlight).toEqual([
      { node: 0, label: 'root box' },
      { node: 5, label: 'node 5' },
    ]);
    expect(stateFromSearch('?scene=bunny&hl=x:a').problems).toEqual([
      'hl: item 1: node must be an integer >= 0, got "x"; using the default',
    ]);
    expect(checkPatch({ highlight: [{ node: 1, label: 'a;b' }] }).problems[0]).toMatch(/^highlight: item 1: label/);
    expect(checkPatch({ highlight: new Array(17).fill(0) }).problems[0]).toMatch(/at most 16/);
    const s0: AppState = { ...defaultState('bunny'), highlight: [{ node: 2, label: 'x' }] };
    expect(applyPatch(s0, { strategy: s0.strategy === 'lbvh' ? 'median' : 'lbvh' }).highlight).toEqual([]);
    expect(applyPatch(s0, { ray: { origin: [0, 0, 0], direction: [1, 0, 0] } }).highlight).toEqual(s0.highlight);
  });

  it('a traversal variant is a new timeline: the step goes back to -1 unless the patch gives it', () => {
    const s0: AppState = { ...defaultState('bunny'), ray: { origin: [0, 0, 9], direction: [0, 0, -1] }, step: 12 };
    expect(applyPatch(s0, { farFirst: true }).step).toBe(-1);
    expect(applyPatch(s0, { noClosestHitPruning: true, step: 40 }).step).toBe(40);
    expect(stateFromSearch('?scene=bunny&farfirst=1&noprune=1').state).toMatchObject({
      farFirst: true,
      noClosestHitPruning: true,
    });
  });

  it('unpadded boxes are a new timeline; a build without the coincident fallback is a new tree', () => {
    const s0: AppState = {
      ...defaultState('centroid-fan'),
      strategy: 'median',
      ray: { origin: [0, 0, 9], direction: [0, 0, -1] },
      step: 12,
      selected: 4,
      highlight: [{ node: 4, label: 'leaf' }],
    };
    expect(applyPatch(s0, { unpaddedBoxes: true })).toMatchObject({ step: -1, selected: 4 });
    // Another tree: node ids of the old one mean nothing in it.
    expect(applyPatch(s0, { coincidentFallback: false })).toMatchObject({ step: -1, selected: -1, highlight: [] });
    // The flag is a build setting: a new scene starts with the fallback on, unless the patch says otherwise.
    const off = { ...s0, coincidentFallback: false };
    expect(applyPatch(off, { scene: 'bunny' }).coincidentFallback).toBe(true);
    expect(applyPatch(off, { scene: 'bunny', coincidentFallback: false }).coincidentFallback).toBe(false);
    // It means something to the median builder only.
    expect(withoutCoincidentFallback(off)).toBe(true);
    expect(withoutCoincidentFallback({ ...off, strategy: 'sah-binned' })).toBe(false);
    expect(withoutCoincidentFallback(s0)).toBe(false);
    expect(stateFromSearch('?scene=centroid-fan&strategy=median&fallback=0&unpadded=1').state).toMatchObject({
      coincidentFallback: false,
      unpaddedBoxes: true,
    });
    expect(stateFromSearch('?scene=bunny&unpadded=yes').problems).toEqual([
      'unpadded: expected true or false, got "yes"; using the default',
    ]);
  });

  it('refuses an invalid typed patch, naming the field, and keeps the state', () => {
    const store = new StateStore();
    expect(() => store.set({ step: -3 })).toThrow(/step: -3 is out of range/);
    expect(store.get().step).toBe(-1);
  });

  it('a new scene starts from its own defaults; a new ray, mode or tree starts the timeline at -1', () => {
    const s0: AppState = {
      ...defaultState('bunny'),
      ray: { origin: [1, 2, 3], direction: [0, 0, 1] },
      step: 9,
      camera: { position: [0, 0, 5], target: [0, 0, 0] },
      selected: 3,
      strategy: 'lbvh',
    };
    const s1 = applyPatch(s0, { scene: 'dragon-11k' });
    expect(s1).toEqual({ ...defaultState('dragon-11k'), engine: s0.engine });
    expect(applyPatch(s0, { scene: 'dragon-11k', strategy: 'median' }).strategy).toBe('median');
    expect(applyPatch(s0, { mode: 'build' }).step).toBe(-1);
    expect(applyPatch(s0, { ray: { origin: [0, 0, 0], direction: [1, 0, 0] } }).step).toBe(-1);
    expect(applyPatch(s0, { strategy: 'median' })).toMatchObject({ step: -1, selected: -1 });
    expect(applyPatch(s0, { mode: 'build', step: 2 }).step).toBe(2);
    expect(applyPatch(s0, { leavesOnly: true }).step).toBe(9);
    expect(sceneBuildDefaults('file:x.obj').strategy).toBe('sah-binned');
  });
});
