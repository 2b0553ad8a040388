/**
 * BVH Lab inside an iframe: the compact chrome (?embed=1), the rules for when it may draw and play (visibility),
 * the content height it reports, and the message bridge to the host page. Loaded only when the page is framed or
 * asked for embed mode, so the stand-alone page carries none of it.
 */
import type { StateStore } from '../app/state';
import type { WorkTracker } from '../app/work';
import type { Visualizer } from '../ui/app';
import type { Panel } from '../ui/panel';
import type { SceneLoader } from '../ui/scene-loader';
import type { ShareLink } from '../ui/share-link';
import type { SceneView } from '../view/scene-view';
import { EmbedBridge, hostOriginOf } from './bridge';
import { buildChrome } from './chrome';
import type { EmbedOptions } from './options';
import { Visibility } from './visibility';

export interface EmbedParts {
  options: EmbedOptions;
  store: StateStore;
  view: SceneView;
  visualizer: Visualizer;
  loader: SceneLoader;
  work: WorkTracker;
  /** Settles when the first scene load has (the `ready` event waits for it). */
  first: Promise<void>;
  app: HTMLElement;
  panel: Panel;
  header: HTMLElement;
  share: ShareLink;
}

export function startEmbed(parts: EmbedParts): void {
  const { options, visualizer } = parts;
  for (const p of options.problems) visualizer.addNotice(p);
  if (options.embed) buildChrome(parts);
  const visibility = new Visibility(parts);
  const host = hostOriginOf(options.origin, document.referrer);
  const bridge = new EmbedBridge(parts, visibility, host);
  bridge.start();
}
