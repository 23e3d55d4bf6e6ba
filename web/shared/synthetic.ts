// Synthetic voiced sound for the workers' start-up warm-ups (see warmUp in each worker).

/**
 * `seconds` of a synthetic vowel at `rateHz`: a pulse train at `f0Hz` through one two-pole
 * resonator (90 Hz wide) per formant, scaled to a peak of 0.3.
 */
export function syntheticVowel(formantsHz: readonly number[], seconds: number, rateHz: number, f0Hz = 120): Float32Array {
  const n = Math.round(seconds * rateHz);
  let x = new Float32Array(n);
  const period = rateHz / f0Hz;
  for (let t = 0; t < n; t += period) x[Math.floor(t)] = 1;
  const r = Math.exp((-Math.PI * 90) / rateHz); // pole radius of a 90 Hz bandwidth
  for (const f of formantsHz) {
    const a1 = 2 * r * Math.cos((2 * Math.PI * f) / rateHz);
    const a2 = -r * r;
    const y = new Float32Array(n);
    for (let i = 0; i < n; i++) y[i] = x[i]! + a1 * (y[i - 1] ?? 0) + a2 * (y[i - 2] ?? 0);
    x = y;
  }
  let peak = 0;
  for (const v of x) peak = Math.max(peak, Math.abs(v));
  for (let i = 0; i < n; i++) x[i] = (0.3 * x[i]!) / peak;
  return x;
}
