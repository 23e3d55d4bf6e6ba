// The first-load WASM module's wasm-bindgen glue, imported by URL instead of bundled.
//
// The Animate page instantiates the module twice — the page for the mouth renderer, the
// analysis worker for everything else — and a bundler puts a copy of the glue (every class
// wrapper and import shim) into each realm's bundle. Loaded from one URL (Vite emits the
// file as a hashed asset), both realms share a single fetch of it.

import type * as Lite from '../pkg/lipsurf_wasm_lite.js';

export type LiteGlue = typeof Lite;

/** The glue module (cached by the browser's module map per realm, by HTTP across realms). */
export function importLiteGlue(): Promise<LiteGlue> {
  return import(/* @vite-ignore */ new URL('../pkg/lipsurf_wasm_lite.js', import.meta.url).href) as Promise<LiteGlue>;
}
