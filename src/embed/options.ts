/**
 * The page options of an embedded BVH Lab, read from its URL. They are not app state (a link to the view leaves
 * them out): ?embed=1 compact chrome, ?controls=0 no control strip, ?autoplay=1 play while at least half visible,
 * ?origin=<host origin> the one origin the message API talks to. Pure; never throws.
 */
export interface EmbedOptions {
  embed: boolean;
  controls: boolean;
  autoplay: boolean;
  /** The host origin named in the URL (normalised, e.g. "https://example.org"), or null. */
  origin: string | null;
  /** What was wrong with the options, each naming its parameter. */
  problems: string[];
}

function flag(params: URLSearchParams, name: string, fallback: boolean, problems: string[]): boolean {
  const v = params.get(name);
  if (v === null) return fallback;
  if (v === '1' || v === 'true') return true;
  if (v === '0' || v === 'false') return false;
  problems.push(`${name}: expected 1 or 0, got "${v.slice(0, 40)}"; using ${fallback ? 1 : 0}`);
  return fallback;
}

/** An origin as the browser writes MessageEvent.origin ("scheme://host[:port]"), or null when it is not one. */
export function normaliseOrigin(text: string): string | null {
  try {
    const u = new URL(text);
    if (u.protocol !== 'http:' && u.protocol !== 'https:') return null;
    if (u.pathname !== '/' || u.search || u.hash || u.username || u.password) return null;
    return u.origin;
  } catch {
    return null;
  }
}

export function readEmbedOptions(search: string): EmbedOptions {
  const params = new URLSearchParams(search);
  const problems: string[] = [];
  const embed = flag(params, 'embed', false, problems);
  const controls = flag(params, 'controls', true, problems);
  const autoplay = flag(params, 'autoplay', false, problems);
  const raw = params.get('origin');
  let origin: string | null = null;
  if (raw !== null) {
    origin = normaliseOrigin(raw);
    if (!origin)
      problems.push(`origin: "${raw.slice(0, 60)}" is not an origin like https://example.org; no host is trusted`);
  }
  return { embed, controls, autoplay, origin, problems };
}
