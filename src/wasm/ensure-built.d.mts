/** Types of ensure-built.mjs (builds src/wasm/build/bvh.wasm when missing or stale). */
export declare const WASM_SOURCE_DIR: string;
export declare const WASM_OUTPUT: string;
export declare function wasmIsFresh(): boolean;
export declare function ensureWasmBuilt(options?: { force?: boolean; quiet?: boolean }): Promise<string>;
