/**
 * Scenes named in the URL, so every scene can be linked: `?scene=<id>` for gallery scenes, and
 * `?scene=torus-knot&triangles=250000` (or `?scene=torus-knot-250k`) for a scale scene at any count,
 * clamped to the allowed range with a message that says so. Pure functions of the query string.
 */
import { compactCount, DEFAULT_SCENE_ID, findScene, parseTessellatedId, SCENES } from './registry';
import {
  MAX_TESSELLATED_TRIANGLES,
  MIN_TESSELLATED_TRIANGLES,
  TESSELLATED_SHAPES,
  type TessellatedShape,
} from './tessellated';

export interface SceneQuery {
  /** Canonical id of the scene to show (always one findScene knows). */
  sceneId: string;
  /** Why the URL was not taken exactly as written (unknown scene, clamped count, ignored parameter), or null. */
  notice: string | null;
}

/** Scale scenes without a count (`?scene=teapot`) get this many triangles. */
export const DEFAULT_TESSELLATED_TRIANGLES = 10_000;

const fmt = new Intl.NumberFormat('en-US');

function isShape(id: string): id is TessellatedShape {
  return (TESSELLATED_SHAPES as readonly string[]).includes(id);
}

/** Clamps a requested count into the allowed range; the notice says what happened. */
export function clampTriangles(shape: string, requested: number): { triangles: number; notice: string | null } {
  const n = Math.round(requested);
  if (n < MIN_TESSELLATED_TRIANGLES) {
    return {
      triangles: MIN_TESSELLATED_TRIANGLES,
      notice: `${shape}: ${fmt.format(requested)} triangles is below the minimum of ${fmt.format(MIN_TESSELLATED_TRIANGLES)}; using ${fmt.format(MIN_TESSELLATED_TRIANGLES)}.`,
    };
  }
  if (n > MAX_TESSELLATED_TRIANGLES) {
    return {
      triangles: MAX_TESSELLATED_TRIANGLES,
      notice: `${shape}: ${fmt.format(requested)} triangles is above the maximum of ${fmt.format(MAX_TESSELLATED_TRIANGLES)}; using ${fmt.format(MAX_TESSELLATED_TRIANGLES)}.`,
    };
  }
  return { triangles: n, notice: null };
}

/** Reads the scene parameters of a query string ("?scene=...&triangles=..."). Never throws. */
export function parseSceneQuery(search: string | URLSearchParams): SceneQuery {
  const params = typeof search === 'string' ? new URLSearchParams(search) : search;
  const requested = (params.get('scene') ?? '').trim().toLowerCase() || DEFAULT_SCENE_ID;
  const trianglesParam = params.get('triangles');

  // A scale shape, named alone or with a count in its id: apply ?triangles= and clamp.
  const fromId = parseTessellatedId(requested);
  const shape = isShape(requested) ? requested : fromId?.shape;
  if (shape) {
    let target = fromId?.triangles ?? DEFAULT_TESSELLATED_TRIANGLES;
    let notice: string | null = null;
    if (trianglesParam !== null) {
      const parsed = Number(trianglesParam.replace(/[,_\s]/g, ''));
      if (trianglesParam.trim() === '' || !Number.isFinite(parsed)) {
        notice = `triangles=${trianglesParam} is not a number; using ${fmt.format(target)} triangles.`;
      } else {
        target = parsed;
      }
    }
    const clamped = clampTriangles(shape, target);
    return { sceneId: `${shape}-${compactCount(clamped.triangles)}`, notice: clamped.notice ?? notice };
  }

  const scene = findScene(requested);
  if (!scene) {
    return {
      sceneId: DEFAULT_SCENE_ID,
      notice: `Unknown scene "${requested}"; showing the default scene instead. Known scenes: ${SCENES.map((s) => s.id).join(', ')}.`,
    };
  }
  const notice =
    trianglesParam !== null
      ? `${scene.title} has a fixed triangle count; triangles=${trianglesParam} was ignored.`
      : null;
  return { sceneId: scene.id, notice };
}

/**
 * The query string that names `sceneId`, keeping any other parameters of `current` (other features' settings).
 * Gallery scenes are `?scene=<id>`; scale scenes off the presets are `?scene=<shape>&triangles=<n>`.
 */
export function sceneSearch(sceneId: string, current: string | URLSearchParams = ''): string {
  const params = new URLSearchParams(current);
  params.delete('triangles');
  const listed = SCENES.some((s) => s.id === sceneId);
  const t = listed ? null : parseTessellatedId(sceneId);
  if (t) {
    params.set('scene', t.shape);
    params.set('triangles', String(t.triangles));
  } else {
    params.set('scene', sceneId);
  }
  return `?${params.toString()}`;
}
