/**
 * Runs a synchronous three.js loader with console output captured: the loaders report malformed
 * input with console.warn/error and carry on, which would flood a terminal (or a fuzz run) and
 * hide the problem. The captured messages are returned so the caller can turn them into an error.
 */

export interface Quieted<T> {
  value: T;
  messages: string[];
}

function silence(messages: string[]): () => void {
  const saved = { log: console.log, warn: console.warn, error: console.error };
  const capture = (...args: unknown[]) => {
    if (messages.length < 20) messages.push(args.map((a) => (a instanceof Error ? a.message : String(a))).join(' '));
  };
  console.log = capture;
  console.warn = capture;
  console.error = capture;
  return () => {
    console.log = saved.log;
    console.warn = saved.warn;
    console.error = saved.error;
  };
}

export function withQuietConsole<T>(run: () => T): Quieted<T> {
  const messages: string[] = [];
  const restore = silence(messages);
  try {
    return { value: run(), messages };
  } finally {
    restore();
  }
}

/**
 * The same for an asynchronous loader (GLTFLoader). Console output of anything else running
 * meanwhile is captured too, which is acceptable in the CLI and in the parsing worker.
 */
export async function withQuietConsoleAsync<T>(run: () => Promise<T>): Promise<Quieted<T>> {
  const messages: string[] = [];
  const restore = silence(messages);
  try {
    return { value: await run(), messages };
  } finally {
    restore();
  }
}
