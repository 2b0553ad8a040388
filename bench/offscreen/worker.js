import { run } from './work.js';
self.onmessage = (e) => run(e.data.canvas, (t) => self.postMessage(t));
