/**
 * The example article (embed-example.html): attaches to its two embedded frames with the host helper and lets the
 * buttons in the text drive them. Each button is disabled while its command runs, and the readouts follow the
 * frames' state events.
 */
import { BVHLab } from './host';

const RAY = { origin: [-8, 1, 6] as [number, number, number], direction: [0.8, 0, -0.6] as [number, number, number] };

async function main(): Promise<void> {
  const rayFrame = document.getElementById('lab-ray') as HTMLIFrameElement;
  const buildFrame = document.getElementById('lab-build') as HTMLIFrameElement;
  const rayOut = document.getElementById('ray-readout')!;
  const buildOut = document.getElementById('build-readout')!;
  const [ray, build] = await Promise.all([BVHLab.attach(rayFrame), BVHLab.attach(buildFrame)]);
  const show = (out: HTMLElement, s: { mode: string; step: number; strategy: string }) =>
    (out.textContent = `${s.mode} mode, ${s.strategy}, step ${s.step}`);
  ray.on('state', ({ state }) => show(rayOut, state));
  build.on('state', ({ state }) => show(buildOut, state));
  if (ray.state) show(rayOut, ray.state);
  if (build.state) show(buildOut, build.state);

  const actions: Record<string, () => Promise<unknown>> = {
    cast: () => ray.command('castRay', RAY),
    step: async () => {
      if (ray.state?.ray === null) await ray.command('castRay', RAY);
      return ray.command('stepForward');
    },
    play: async () => {
      if (ray.state?.ray === null) await ray.command('castRay', RAY);
      return ray.command('play');
    },
    end: async () => {
      const steps = ((await ray.command('castRay', RAY)) as { steps: number }).steps;
      return ray.command('seek', { step: steps - 1 });
    },
    sah: async () => {
      await build.command('setStrategy', { strategy: 'sah-binned' });
      return build.command('seek', { step: 5 });
    },
    median: async () => {
      await build.command('setStrategy', { strategy: 'median' });
      return build.command('seek', { step: 5 });
    },
  };
  for (const b of document.querySelectorAll<HTMLButtonElement>('button.drive')) {
    b.addEventListener('click', () => {
      const run = actions[b.dataset.do ?? ''];
      if (!run) return;
      b.disabled = true;
      run()
        .catch((err: Error) => {
          const out = b.dataset.lab === 'ray' ? rayOut : buildOut;
          out.textContent = `Error: ${err.message}`;
        })
        .finally(() => (b.disabled = false));
    });
  }
  document.body.dataset.attached = 'true';
}

void main();
