// frameWorker: the module Web Worker that decodes streamed frames off the main thread.
// All logic lives in FrameDecoding.js; this file only binds it to the worker global.
import { FrameDecodingCore, fetchDraco } from './FrameDecoding.js';

const core = new FrameDecodingCore((message, transfer) => self.postMessage(message, transfer),
  (decoderPath) => fetchDraco(decoderPath));
self.onmessage = (event) => core.handle(event.data);
