// Plot geometry shared by the views (web/ui/views): ranges, axes with "nice" ticks, and
// boxes in CSS pixels. Data alone, no canvas, so it can be unit-tested.

export interface Range {
  min: number;
  max: number;
}

export interface Tick {
  value: number;
  /** Position along the axis in CSS pixels. */
  px: number;
  label: string;
}

export interface Axis {
  range: Range;
  ticks: Tick[];
  label: string;
}

export interface Rect {
  x: number;
  y: number;
  width: number;
  height: number;
}

export interface Margins {
  left: number;
  right: number;
  top: number;
  bottom: number;
}

/**
 * "Nice" tick values (1, 2 or 5 × 10^k apart) inside [min, max], about `target` of them.
 * An empty or inverted range gives no ticks.
 */
export function niceTicks(min: number, max: number, target = 5): number[] {
  if (!(Number.isFinite(min) && Number.isFinite(max)) || max <= min || target < 1) return [];
  // The 1-2-5 step nearest (in ratio) to the step that would give exactly `target` ticks.
  const rough = (max - min) / target;
  const magnitude = 10 ** Math.floor(Math.log10(rough));
  let step = magnitude;
  for (const m of [2, 5, 10]) {
    if (Math.abs(Math.log(m * magnitude / rough)) < Math.abs(Math.log(step / rough))) step = m * magnitude;
  }
  const first = Math.ceil(min / step - 1e-9);
  const last = Math.floor(max / step + 1e-9);
  const ticks: number[] = [];
  for (let k = first; k <= last; k++) ticks.push(roundToStep(k * step, step));
  return ticks;
}

/** Removes binary noise such as 0.30000000000000004 from a multiple of `step`. */
function roundToStep(value: number, step: number): number {
  const decimals = Math.max(0, -Math.floor(Math.log10(step)) + 1);
  return Number(value.toFixed(decimals));
}

/** Label of a tick, with as many decimals as the step needs. */
export function tickLabel(value: number, step: number): string {
  const decimals = step >= 1 ? 0 : Math.min(6, Math.ceil(-Math.log10(step) - 1e-9));
  return value.toFixed(decimals);
}
