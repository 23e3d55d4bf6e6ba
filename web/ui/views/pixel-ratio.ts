// The device pixel ratio changes without any resize when the window moves to a screen of
// another density (and with one when the page is zoomed). Canvases sized for the old ratio
// would be scaled by the browser and blur, so the views re-size their backing stores then.

const listeners: Array<() => void> = [];
/** Held here: a MediaQueryList that nothing references may be collected with its listener. */
let query: MediaQueryList | null = null;

/** Watches a query for the ratio of now: it stops matching when the ratio changes. */
function watch(): void {
  query = matchMedia(`(resolution: ${window.devicePixelRatio || 1}dppx)`);
  query.addEventListener(
    'change',
    () => {
      watch();
      for (const f of listeners) f();
    },
    { once: true },
  );
}

/** Calls `onChange` after every change of `window.devicePixelRatio`. */
export function onPixelRatioChange(onChange: () => void): void {
  listeners.push(onChange);
  if (!query) watch();
}
