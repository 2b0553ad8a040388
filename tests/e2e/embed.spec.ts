/**
 * The embeddable frame end to end, with the host page on another origin than the app: the host pages are served
 * by a small server of this test at localhost:PORT+10 (and a third origin at localhost:PORT+11), the app by the
 * preview server at 127.0.0.1:PORT. Checked: the ready event, every command and its one reply (and ok:false for malformed
 * ones), state and resize events, the origin rules, no frames while scrolled out of view, a deep link reproduced
 * pixel for pixel, the sandbox message, the compact chrome and the example article.
 */
import { readFileSync } from 'node:fs';
import { createServer, type Server } from 'node:http';
import { expect, test, type Frame, type Page } from '@playwright/test';
import type { EmbedTestWindow } from '../../src/embed/bridge';

const PORT = Number(process.env.BVHLAB_E2E_PORT ?? 4173);
const APP = `http://127.0.0.1:${PORT}`;
/** The host pages' origin (a small server of this test, on the loopback like the app, so Chromium lets it frame). */
const HOST_PORT = PORT + 10;
const HOST = `http://localhost:${HOST_PORT}`;
/** A third origin, whose page tries to drive the frame. */
const OTHER = `http://localhost:${HOST_PORT + 1}`;
const FIXTURES = new URL('./fixtures/', import.meta.url);
const RAY = 'ray=-8,1,6,0.8,0,-0.6';

interface HostEvent {
  event: string;
  id?: number | string;
  data?: Record<string, unknown>;
  at: number;
  origin: string;
}

/** A host page at `origin` with one iframe of the app, collecting the frame's messages in window.events. */
function hostHtml(src: string, opts: { sandbox?: string; spacer?: boolean; third?: boolean } = {}): string {
  const sandbox = opts.sandbox ? ` sandbox="${opts.sandbox}"` : '';
  return `<!doctype html><html><body style="margin:0">
<iframe id="lab" src="${src}"${sandbox} style="width:700px;height:450px;border:0;display:block"></iframe>
${opts.spacer ? '<div id="spacer" style="height:3000px"></div>' : ''}
${opts.third ? `<iframe id="third" src="${OTHER}/third.html" style="width:10px;height:10px"></iframe>` : ''}
<script>
  window.events = [];
  window.addEventListener('message', (e) => {
    if (e.source !== document.getElementById('lab').contentWindow) return;
    window.events.push({ ...e.data, at: performance.now(), origin: e.origin });
  });
  let next = 1;
  window.send = (command, args, transfer) =>
    new Promise((resolve) => {
      const id = next++;
      const onReply = (e) => {
        if (e.data && e.data.event === 'reply' && e.data.id === id) {
          window.removeEventListener('message', onReply);
          resolve(e.data.data);
        }
      };
      window.addEventListener('message', onReply);
      const msg = { bvhlab: 1, id, command };
      if (args !== undefined) msg.args = args;
      document.getElementById('lab').contentWindow.postMessage(msg, '${APP}', transfer || []);
    });
</script></body></html>`;
}

/** The third origin's page: posts a command to its parent's BVH Lab frame when told to. */
const THIRD_HTML = `<!doctype html><script>
  window.addEventListener('message', (e) => {
    if (e.data === 'go') parent.frames[0].postMessage({ bvhlab: 1, id: 'evil', command: 'setStrategy', args: { strategy: 'lbvh' } }, '*');
  });
</script>`;

const servers: Server[] = [];

test.beforeAll(async () => {
  // GET /article.html?cfg=<JSON of { src, opts }> on the host origin; the third origin serves its one page.
  const serve = (port: number, page: (url: URL) => string) =>
    new Promise<void>((resolve) => {
      const server = createServer((req, res) => {
        res.writeHead(200, { 'content-type': 'text/html; charset=utf-8' });
        res.end(page(new URL(req.url ?? '/', `http://localhost:${port}`)));
      });
      servers.push(server);
      server.listen(port, '127.0.0.1', () => resolve());
    });
  await serve(HOST_PORT, (url) => {
    const cfg = JSON.parse(url.searchParams.get('cfg') ?? '{}') as {
      src: string;
      opts: Parameters<typeof hostHtml>[1];
    };
    return hostHtml(cfg.src, cfg.opts);
  });
  await serve(HOST_PORT + 1, () => THIRD_HTML);
});

test.afterAll(async () => {
  await Promise.all(servers.map((s) => new Promise((r) => s.close(r))));
});

async function openHost(page: Page, src: string, opts: Parameters<typeof hostHtml>[1] = {}) {
  await page.goto(`${HOST}/article.html?cfg=${encodeURIComponent(JSON.stringify({ src, opts }))}`);
}

function labFrame(page: Page): Frame {
  const f = page.frames().find((fr) => fr.url().startsWith(APP));
  if (!f) throw new Error('no BVH Lab frame');
  return f;
}

const events = (page: Page) => page.evaluate(() => (window as unknown as { events: HostEvent[] }).events);
const send = (page: Page, command: string, args?: unknown) =>
  page.evaluate(
    ([c, a]) => (window as unknown as { send(c: unknown, a: unknown): Promise<Record<string, unknown>> }).send(c, a),
    [command, args] as const,
  );
const frameState = (f: Frame) => f.evaluate(() => window.__bvhlab!.state()!);

async function waitReady(page: Page) {
  await expect.poll(async () => (await events(page)).some((e) => e.event === 'ready')).toBe(true);
}

test.use({ reducedMotion: 'reduce' });

test('ready arrives once the first scene is drawn, with version 1 and the state; events go to the host origin only', async ({
  page,
}) => {
  await openHost(page, `${APP}/?embed=1&scene=bunny&strategy=median&${RAY}`);
  await waitReady(page);
  const evs = await events(page);
  const ready = evs.find((e) => e.event === 'ready')!;
  expect(ready.origin).toBe(APP);
  expect(ready.data!.version).toBe(1);
  const state = ready.data!.state as { scene: string; strategy: string; ray: unknown };
  expect(state.scene).toBe('bunny');
  expect(state.strategy).toBe('median');
  expect(state.ray).toEqual({ origin: [-8, 1, 6], direction: [0.8, 0, -0.6] });
  const f = labFrame(page);
  await expect(f.locator('body')).toHaveAttribute('data-ready', 'true');
  // The ray of the link was recorded before ready.
  expect((await f.evaluate(() => window.__bvhlab!.app()!)).recorded).toBe(true);
  expect(evs.filter((e) => e.event === 'ready')).toHaveLength(1);
});

test('every command gets exactly one reply once its effect is on screen; malformed ones are refused by name', async ({
  page,
}) => {
  test.setTimeout(180_000);
  await openHost(page, `${APP}/?embed=1&scene=bunny`);
  await waitReady(page);
  const f = labFrame(page);

  const got = await send(page, 'getState');
  expect(got).toMatchObject({ ok: true, result: { scene: 'bunny', mode: 'ray', ray: null } });

  // castRay: recorded and drawn when the reply comes.
  const cast = await send(page, 'castRay', { origin: [-8, 1, 6], direction: [0.8, 0, -0.6] });
  expect(cast.ok).toBe(true);
  const steps = (cast.result as { steps: number }).steps;
  expect(steps).toBeGreaterThan(10);
  expect((await f.evaluate(() => window.__bvhlab!.app()!)).length).toBe(steps);

  expect(await send(page, 'seek', { step: 5 })).toEqual({ ok: true, result: { step: 5 } });
  expect((await f.evaluate(() => window.__bvhlab!.app()!)).cursor).toBe(5);
  expect(await send(page, 'stepForward')).toEqual({ ok: true, result: { step: 6 } });
  expect(await send(page, 'stepBack')).toEqual({ ok: true, result: { step: 5 } });
  expect(await send(page, 'seek', { step: steps })).toEqual({
    ok: false,
    error: `seek: step ${steps} is out of range -1..${steps - 1}`,
  });
  expect((await frameState(f)).step).toBe(5);

  expect(await send(page, 'play')).toEqual({ ok: true });
  await expect.poll(() => f.evaluate(() => window.__bvhlab!.app()!.playing)).toBe(true);
  expect(await send(page, 'pause')).toEqual({ ok: true });
  expect(await f.evaluate(() => window.__bvhlab!.app()!.playing)).toBe(false);

  // setStrategy rebuilds the tree before it answers.
  const strat = await send(page, 'setStrategy', { strategy: 'lbvh' });
  expect(strat).toMatchObject({ ok: true, result: { strategy: 'lbvh' } });
  await expect(f.getByTestId('stat-strategy')).toHaveText('LBVH (Morton codes)');

  // setMode build, then a seek records the build first.
  expect(await send(page, 'setMode', { mode: 'build' })).toMatchObject({ ok: true, result: { mode: 'build' } });
  expect(await send(page, 'seek', { step: 3 })).toEqual({ ok: true, result: { step: 3 } });
  expect(await f.evaluate(() => window.__bvhlab!.app()!)).toMatchObject({ mode: 'build', cursor: 3 });

  // setState: several fields at once.
  const set = await send(page, 'setState', { mode: 'ray', depth: [1, 3], leavesOnly: true });
  expect(set).toMatchObject({ ok: true, result: { mode: 'ray', depth: [1, 3], leavesOnly: true } });
  await expect(f.getByTestId('boxes-leaves-only')).toBeChecked();

  // setScene: the new tree is built and drawn when the reply comes.
  const scene = await send(page, 'setScene', { scene: 'scattered' });
  expect(scene).toMatchObject({ ok: true, result: { scene: 'scattered' } });
  await expect(f.locator('body')).toHaveAttribute('data-scene', 'scattered');
  expect(await f.getByTestId('stat-triangles').textContent()).toBe('80');

  // Malformed commands: an ok:false reply naming the problem, and nothing changes.
  const before = await frameState(f);
  const refusals: [string, unknown, string][] = [
    ['fly', undefined, 'command: unknown command "fly"'],
    ['seek', { step: 'x' }, 'seek: step: expected an integer, got "x"'],
    ['castRay', { origin: [0, 0], direction: [1, 0, 0] }, 'castRay: origin: expected 3 numbers, got 2'],
    ['setScene', { scene: 'moon' }, 'setScene: scene: unknown scene "moon"'],
    ['setStrategy', { strategy: 'best' }, 'setStrategy: strategy: expected one of'],
    ['setMode', { mode: 'dance' }, 'setMode: mode: expected one of'],
    ['setState', { step: -4 }, 'setState: step: -4 is out of range'],
    ['loadMesh', { name: 'a.obj', bytes: 'nope' }, 'loadMesh: bytes: expected an ArrayBuffer'],
  ];
  for (const [c, a, error] of refusals) {
    const r = await send(page, c, a);
    expect(r.ok, c).toBe(false);
    expect(String(r.error).startsWith(error), `${c}: ${String(r.error)}`).toBe(true);
  }
  expect(await frameState(f)).toEqual(before);

  // loadMesh: a valid file replaces the scene; a broken one gets the file's error and the scene stays.
  const tetra = readFileSync(new URL('tetrahedron.obj', FIXTURES));
  const loaded = await page.evaluate(
    ([text]) => {
      const bytes = new TextEncoder().encode(text).buffer;
      return (window as unknown as { send(c: string, a: unknown, t: Transferable[]): Promise<unknown> }).send(
        'loadMesh',
        { name: 'tetrahedron.obj', bytes },
        [bytes],
      );
    },
    [tetra.toString('utf8')],
  );
  expect(loaded).toMatchObject({ ok: true, result: { scene: 'file:tetrahedron.obj' } });
  await expect(f.getByTestId('stat-triangles')).toHaveText('4');
  const broken = readFileSync(new URL('truncated.ply', FIXTURES));
  const bad = (await page.evaluate(
    ([b64]) => {
      const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0)).buffer;
      return (window as unknown as { send(c: string, a: unknown, t: Transferable[]): Promise<unknown> }).send(
        'loadMesh',
        { name: 'truncated.ply', bytes },
        [bytes],
      );
    },
    [broken.toString('base64')],
  )) as { ok: boolean; error: string };
  expect(bad.ok).toBe(false);
  expect(bad.error).toMatch(/^loadMesh: .*truncated\.ply/);
  expect((await frameState(f)).scene).toBe('file:tetrahedron.obj');
  await expect(f.getByTestId('stat-triangles')).toHaveText('4');

  // Exactly one reply per id.
  const replies = (await events(page)).filter((e) => e.event === 'reply');
  const ids = replies.map((r) => r.id);
  expect(new Set(ids).size).toBe(ids.length);
});

test('state events follow each change, at most 10 a second, and resize reports a height that fits', async ({
  browser,
}) => {
  // Without reduced motion: the timeline plays and changes the step many times a second.
  const page = await browser.newPage({ reducedMotion: 'no-preference' });
  await openHost(page, `${APP}/?embed=1&scene=bunny&${RAY}`);
  await waitReady(page);
  const f = labFrame(page);
  await expect.poll(async () => (await events(page)).some((e) => e.event === 'resize')).toBe(true);
  const initialResize = (await events(page)).find((e) => e.event === 'resize');
  await page.evaluate(() => ((window as unknown as { events: unknown[] }).events.length = 0));
  expect(await send(page, 'play')).toEqual({ ok: true });
  await expect
    .poll(async () => (await events(page)).filter((e) => e.event === 'state').length, { timeout: 20_000 })
    .toBeGreaterThan(5);
  await send(page, 'pause');
  const states = (await events(page)).filter((e) => e.event === 'state');
  // At most 10 a second, judged by the frame's clock when it posted them (arrival times bunch on a busy host).
  const posted = await f.evaluate(() => (window as EmbedTestWindow).__bvhlabEmbed!.statePostedAt());
  expect(posted.length).toBeGreaterThanOrEqual(states.length);
  for (let i = 1; i < posted.length; i++) expect(posted[i] - posted[i - 1]).toBeGreaterThanOrEqual(100);
  // The last state event is the frame's state once it settles.
  await expect
    .poll(async () => {
      const s = (await events(page)).filter((e) => e.event === 'state');
      return (s[s.length - 1].data!.state as { step: number }).step;
    })
    .toBe((await frameState(f)).step);

  // resize: the reported height is the content's; an iframe of that height shows it all without scrolling.
  expect(initialResize).toBeDefined();
  await page.evaluate(() => (document.getElementById('lab')!.style.width = '640px'));
  await expect.poll(async () => (await events(page)).filter((e) => e.event === 'resize').length).toBeGreaterThan(0);
  const last = (await events(page)).filter((e) => e.event === 'resize').pop()!;
  const height = last.data!.height as number;
  expect(height).toBeGreaterThan(250);
  expect(height).toBeLessThan((initialResize!.data!.height as number) + 1);
  await page.evaluate((h) => (document.getElementById('lab')!.style.height = `${h}px`), height);
  await expect
    .poll(() => f.evaluate(() => document.documentElement.scrollHeight - document.documentElement.clientHeight))
    .toBeLessThanOrEqual(0);
  await page.close();
});

test('commands from a third origin are ignored with a warning; ?origin= naming another origin sends nothing', async ({
  page,
}) => {
  const warnings: string[] = [];
  page.on('console', (m) => {
    if (m.type() === 'warning') warnings.push(m.text());
  });
  await openHost(page, `${APP}/?embed=1&scene=bunny`, { third: true });
  await waitReady(page);
  const f = labFrame(page);
  const third = page.frames().find((fr) => fr.url().startsWith(OTHER))!;
  await third.evaluate(() => window.postMessage('go', '*'));
  await expect.poll(() => warnings.some((w) => w.includes(`ignored a message from ${OTHER}`))).toBe(true);
  expect((await frameState(f)).strategy).toBe('median');
  expect((await events(page)).some((e) => e.id === 'evil')).toBe(false);
  // The host's own commands still work.
  expect((await send(page, 'getState')).ok).toBe(true);

  // A frame told to talk to another origin sends this host nothing, not even ready, and ignores its commands.
  const page2 = await page.context().newPage();
  await openHost(page2, `${APP}/?embed=1&scene=bunny&origin=${encodeURIComponent(OTHER)}`);
  const f2 = labFrame(page2);
  await expect(f2.locator('body')).toHaveAttribute('data-ready', 'true');
  await page2.evaluate(() => {
    void (window as unknown as { send(c: string, a: unknown): Promise<unknown> }).send('setStrategy', {
      strategy: 'lbvh',
    });
  });
  await page2.waitForTimeout(1500);
  expect(await events(page2)).toEqual([]);
  expect((await frameState(f2)).strategy).toBe('median');
  await page2.close();
});

test('scrolled out of view the frame draws nothing for 2 s and pauses; scrolled back it plays on', async ({
  browser,
}) => {
  const page = await browser.newPage({ reducedMotion: 'no-preference', viewport: { width: 900, height: 700 } });
  await openHost(page, `${APP}/?embed=1&autoplay=1&scene=bunny&${RAY}`, { spacer: true });
  await waitReady(page);
  const f = labFrame(page);
  await expect.poll(() => f.evaluate(() => window.__bvhlab!.app()!.playing)).toBe(true);
  // Slow enough that it is still playing when we come back.
  await f.getByTestId('player-speed').selectOption('1');
  await page.evaluate(() => window.scrollTo(0, 2000));
  await expect.poll(() => f.evaluate(() => window.__bvhlab!.app()!.playing)).toBe(false);
  // The render worker has confirmed it holds frames back (frames it drew before that are counted first).
  await expect.poll(() => f.evaluate(() => window.__bvhlab!.renderPending())).toBe(false);
  const before = await f.evaluate(() => window.__bvhlab!.renderCount());
  const cursor = await f.evaluate(() => window.__bvhlab!.app()!.cursor);
  await page.waitForTimeout(2000);
  expect(await f.evaluate(() => window.__bvhlab!.renderCount())).toBe(before);
  expect(await f.evaluate(() => window.__bvhlab!.app()!.cursor)).toBe(cursor);
  await page.evaluate(() => window.scrollTo(0, 0));
  await expect.poll(() => f.evaluate(() => window.__bvhlab!.app()!.playing)).toBe(true);
  await expect.poll(() => f.evaluate(() => window.__bvhlab!.renderCount())).toBeGreaterThan(before);
  await page.close();
});

test('a deep link reproduces ray, step and camera: two loads of the copied link draw the same pixels', async ({
  page,
  browser,
}) => {
  await page.goto(`./?scene=bunny&${RAY}`);
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.recorded)).toBe(true);
  // Step to 14 and turn the camera (keyboard orbit), as a user would.
  await page.locator('body').click({ position: { x: 5, y: 5 } });
  for (let i = 0; i < 15; i++) await page.keyboard.press('ArrowRight');
  await page.getByTestId('view-canvas').focus();
  await page.keyboard.press('ArrowLeft');
  await page.keyboard.press('ArrowUp');
  await page.getByTestId('copy-link').click();
  const link = await page.getByTestId('share-url').inputValue();
  const url = new URL(link);
  expect(url.searchParams.get('step')).toBe('14');
  expect(url.searchParams.get('ray')).toBe('-8,1,6,0.8,0,-0.6');
  expect(url.searchParams.get('cam')).toMatch(/^(-?[\d.e+-]+,){5}-?[\d.e+-]+$/);
  const original = await page.evaluate(() => window.__bvhlab!.state()!);

  const load = async () => {
    const p = await browser.newPage({ reducedMotion: 'reduce', viewport: { width: 1100, height: 760 } });
    await p.goto(link);
    await expect.poll(() => p.evaluate(() => window.__bvhlab!.app()!.cursor)).toBe(14);
    await p.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const state = await p.evaluate(() => window.__bvhlab!.state()!);
    const px = await p.evaluate(async () => {
      const { width, height, data } = await window.__bvhlab!.readPixels();
      return { width, height, data: Array.from(data) };
    });
    await p.close();
    return { state, px };
  };
  const a = await load();
  const b = await load();
  expect(a.state).toEqual(original);
  expect(b.state).toEqual(original);
  expect(a.px.width).toBe(b.px.width);
  let differ = 0;
  for (let i = 0; i < a.px.data.length; i++) if (Math.abs(a.px.data[i] - b.px.data[i]) > 2) differ++;
  expect(differ).toBe(0);
  // And not a blank canvas: the mesh and the ray are drawn.
  expect(new Set(a.px.data.filter((_, i) => i % 4 === 0)).size).toBeGreaterThan(20);
});

test('bad link parameters are listed by name, and the rest of the link still applies', async ({ page }) => {
  await page.goto('./?scene=bunny&strategy=lbvh&ray=1,2,3,4,5&step=x&zoom=2');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  const notices = page.getByTestId('notices');
  await expect(notices).toContainText('ray: expected 6 numbers, got 5');
  await expect(notices).toContainText('step: expected an integer, got "x"');
  await expect(notices).toContainText('zoom: unknown parameter');
  await expect(page.getByTestId('stat-strategy')).toHaveText('LBVH (Morton codes)');
});

test('inside sandbox="allow-scripts" alone the frame names the flags it needs and posts an error event', async ({
  page,
}) => {
  await openHost(page, `${APP}/?embed=1&scene=bunny`, { sandbox: 'allow-scripts' });
  await expect
    .poll(async () => (await events(page)).find((e) => e.event === 'error')?.data?.message ?? '')
    .toContain('allow-scripts allow-same-origin');
  const frame = page.frameLocator('#lab');
  await expect(frame.getByTestId('sandbox-message')).toContainText('sandbox="allow-scripts allow-same-origin"');
});

test('embed mode: compact chrome at 700 x 450, controls=0 hides the strip, Open in BVH Lab keeps the view', async ({
  page,
}) => {
  await page.setViewportSize({ width: 700, height: 450 });
  await page.goto(`./?embed=1&scene=bunny&${RAY}&step=3`);
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.cursor)).toBe(3);
  await expect(page.locator('header')).toBeHidden();
  await expect(page.getByTestId('embed-strip')).toBeVisible();
  await expect(page.getByTestId('player-play')).toBeVisible();
  const strip = (await page.getByTestId('embed-strip').boundingBox())!;
  expect(strip.y + strip.height).toBeLessThanOrEqual(450);
  const open = new URL((await page.getByTestId('embed-open').getAttribute('href'))!);
  expect(open.searchParams.get('embed')).toBeNull();
  expect(open.searchParams.get('step')).toBe('3');
  expect(open.searchParams.get('ray')).toBe('-8,1,6,0.8,0,-0.6');
  // The panel is a menu.
  await expect(page.getByTestId('stats')).toBeHidden();
  await page.getByTestId('embed-menu').click();
  await expect(page.getByTestId('stats')).toBeVisible();

  await page.goto('./?embed=1&controls=0&scene=bunny');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  await expect(page.getByTestId('embed-strip')).toBeHidden();
});

test('the example article drives its two frames through the host helper', async ({ page }) => {
  test.setTimeout(150_000);
  await page.goto('./embed-example.html');
  await expect(page.locator('body')).toHaveAttribute('data-attached', 'true', { timeout: 60_000 });
  const ray = (await (await page.locator('#lab-ray').elementHandle())!.contentFrame())!;
  const build = (await (await page.locator('#lab-build').elementHandle())!.contentFrame())!;
  await page.getByTestId('ex-end').click();
  await expect(page.getByTestId('ex-end')).toBeEnabled();
  const snap = await ray.evaluate(() => window.__bvhlab!.app()!);
  expect(snap.recorded).toBe(true);
  expect(snap.cursor).toBe(snap.length - 1);
  await page.getByTestId('ex-sah').click();
  await expect(page.getByTestId('ex-sah')).toBeEnabled();
  expect(await build.evaluate(() => window.__bvhlab!.state()!)).toMatchObject({
    strategy: 'sah-binned',
    mode: 'build',
    step: 5,
  });
  await expect(page.locator('#build-readout')).toHaveText('build mode, sah-binned, step 5');
});
