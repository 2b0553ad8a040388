/** Usage lines of the CLI commands (kept apart so `--help` loads no command code). */
export const BENCH_USAGE =
  'bvhlab bench MESH... [--rays N] [--repeat N] [--cold N] [--leaf N] [--seed N] [--json] [--core ts|wasm]';
export const STATS_USAGE =
  'bvhlab stats MESH|SCENE.json [--strategy median|sah-sweep|sah-binned|lbvh] [--bins N] [--leaf N] [--json] [--core ts|wasm] [--three SAH|CENTER]';
export const TRACE_USAGE =
  'bvhlab trace MESH|SCENE.json --rays RAYS.json [--strategy ...] [--bins N] [--leaf N] [--any] [--triangle watertight|moller] [--json] [--core ts|wasm]';
export const COMPARE_USAGE =
  'bvhlab compare MESH [--core ts|wasm] [--quick] [--knobs strategy,leaf,triangle,engine,refit] [--amplitude A] [--json|--csv]';
export const COLLIDE_USAGE =
  'bvhlab collide A B [--transform T.json] [--first] [--strategy ...] [--bins N] [--leaf N] [--json] [--core ts|wasm]';
export const NEAREST_USAGE =
  'bvhlab nearest MESH --points P.json [--strategy ...] [--bins N] [--leaf N] [--json] [--core ts|wasm]';
export const CULL_USAGE = 'bvhlab cull MESH --frustum F.json [--strategy ...] [--bins N] [--leaf N] [--json]';
export const RANGE_USAGE =
  'bvhlab range MESH --points P.json --radius R [--strategy ...] [--bins N] [--leaf N] [--json] [--core ts|wasm]';
