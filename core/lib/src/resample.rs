//! Rational polyphase resampling with a Kaiser-windowed sinc anti-aliasing filter.
//!
//! The analysis only looks at 0–`passband_hz`, so the filter is designed for that:
//! flat to `passband_hz`, and everything that could alias *into* the passband
//! (above `out_rate − passband_hz`) attenuated by ~70 dB. Aliases landing between the
//! passband and the output Nyquist frequency are harmless and buy a short filter.
//!
//! Dot products use explicit independent lanes ([`dot`]): the compiler vectorises them on
//! every target and the summation order — hence every output bit — is the same everywhere.

use crate::{Error, Result};

/// Above this many polyphase branches the phase is quantised to this many steps
/// (time error below 1/8192 of an input sample: far under the analysis' resolution).
const MAX_PHASES: usize = 4096;
/// Longest output period whose windows are tabulated (see `Resampler::pattern`).
const MAX_PATTERN: u64 = 16_384;

/// A designed resampler from one rate to another.
#[derive(Debug, Clone)]
pub struct Resampler {
    in_rate_hz: u32,
    out_rate_hz: u32,
    /// Output step per input sample as the fraction `up / down`.
    up: u64,
    down: u64,
    /// Taps per branch (a multiple of 16, the width of [`dot`]).
    taps: usize,
    /// `phases × taps` coefficients; branch p is the filter delayed by p/phases samples.
    table: Vec<f32>,
    phases: usize,
    /// Input samples before the centre tap.
    half: usize,
    /// Output j and output j + up read the same coefficient row, `down` input samples apart.
    /// For one such period (when `up` is small enough to tabulate): per output, the offset of
    /// its first input sample from the period's start (`1 − half` or later) and the start of
    /// its coefficient row. Empty when `up` is too large; the loop then steps the phase itself.
    pattern: Vec<(isize, usize)>,
    /// Input samples spanned by the outputs in `pattern`.
    pattern_step: isize,
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Zeroth-order modified Bessel function of the first kind (series; converges fast for β ≤ 12).
fn bessel_i0(x: f64) -> f64 {
    let mut sum = 1.0;
    let mut term = 1.0;
    let q = x * x / 4.0;
    for k in 1..64 {
        term *= q / (k as f64 * k as f64);
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

/// Attenuation the filter is designed for, when its length allows.
const ATTEN_DB: f64 = 70.0;
/// The least attenuation accepted when the filter is shortened to a multiple of 16 taps.
const MIN_ATTEN_DB: f64 = 66.0;

/// Kaiser's estimate of the taps for `ATTEN_DB` over `transition` (cycles per input sample),
/// taken to the nearest multiple of 16 (the width of [`dot`]) rather than always up: 44.1 kHz
/// needs 97 taps, and 96 keep 69.8 dB where 112 cost 17 % more. The attenuation those taps
/// reach (at most `ATTEN_DB`) sets the window's β.
fn filter_length(transition: f64) -> (usize, f64) {
    let reach = |taps: usize| 7.95 + 14.36 * transition * (taps - 1) as f64;
    let n_est = (ATTEN_DB - 7.95) / (14.36 * transition) + 1.0;
    let mut taps = ((n_est / 16.0).round() as usize).max(1) * 16;
    if reach(taps) < MIN_ATTEN_DB {
        taps += 16;
    }
    (taps, reach(taps).min(ATTEN_DB))
}

impl Resampler {
    /// Design a resampler that keeps `0..passband_hz` (which must lie below both Nyquist rates).
    pub fn new(in_rate_hz: u32, out_rate_hz: u32, passband_hz: f64) -> Result<Self> {
        if in_rate_hz == 0 || out_rate_hz == 0 {
            return Err(Error::InvalidInput("sample rate must be positive".into()));
        }
        let nyq = 0.5 * in_rate_hz.min(out_rate_hz) as f64;
        if !(passband_hz > 0.0 && passband_hz < nyq) {
            return Err(Error::InvalidInput(format!(
                "passband {passband_hz} Hz does not fit below {nyq} Hz"
            )));
        }
        let g = gcd(in_rate_hz as u64, out_rate_hz as u64);
        let (up, down) = (out_rate_hz as u64 / g, in_rate_hz as u64 / g);
        let fin = in_rate_hz as f64;
        let fout = out_rate_hz as f64;
        // Stopband starts where a component would alias into the passband: for
        // decimation `fout − passband`, for interpolation the input's own images `fin − passband`.
        let stop_hz = (fout.min(fin) - passband_hz).max(passband_hz * 1.05);
        let cutoff_hz = 0.5 * (passband_hz + stop_hz);
        let transition = (stop_hz - passband_hz) / fin; // cycles per input sample
        let (taps, atten_db) = filter_length(transition);
        let beta = 0.1102 * (atten_db - 8.7);
        let half = taps / 2;
        let phases = (up as usize).min(MAX_PHASES);
        let fc = cutoff_hz / fin; // cycles per input sample
        let i0_beta = bessel_i0(beta);
        let mut table = vec![0.0f32; phases * taps];
        for p in 0..phases {
            let frac = p as f64 / phases as f64;
            let row = &mut table[p * taps..(p + 1) * taps];
            let mut sum = 0.0;
            let mut vals = vec![0.0f64; taps];
            for (k, v) in vals.iter_mut().enumerate() {
                // Tap k multiplies input sample (base − half + 1 + k); the output sits at base + frac.
                let t = (k as f64 - (half as f64 - 1.0)) - frac;
                let x = 2.0 * fc * t;
                let sinc = if x.abs() < 1e-12 {
                    1.0
                } else {
                    (std::f64::consts::PI * x).sin() / (std::f64::consts::PI * x)
                };
                let r = t / (half as f64);
                let w = if r.abs() >= 1.0 { 0.0 } else { bessel_i0(beta * (1.0 - r * r).sqrt()) / i0_beta };
                *v = 2.0 * fc * sinc * w;
                sum += *v;
            }
            // Unit DC gain per branch, so a constant stays exactly constant.
            for (dst, v) in row.iter_mut().zip(&vals) {
                *dst = (*v / sum) as f32;
            }
        }
        let mut r = Resampler {
            in_rate_hz,
            out_rate_hz,
            up,
            down,
            taps,
            table,
            phases,
            half,
            pattern: Vec::new(),
            pattern_step: 0,
        };
        if up <= MAX_PATTERN {
            // Whole periods, at least 64 outputs (decimation by 2 has a period of one).
            let periods = 64u64.div_ceil(up);
            let mut pattern = Vec::with_capacity((periods * up) as usize);
            r.windows((periods * up) as usize, |start, row| pattern.push((start, row)));
            r.pattern = pattern;
            r.pattern_step = (periods * down) as isize;
        }
        Ok(r)
    }

    pub fn in_rate_hz(&self) -> u32 {
        self.in_rate_hz
    }

    pub fn out_rate_hz(&self) -> u32 {
        self.out_rate_hz
    }

    /// Number of output samples for `n_in` input samples (the same duration, rounded up).
    pub fn output_len(&self, n_in: usize) -> usize {
        ((n_in as u64 * self.up).div_ceil(self.down)) as usize
    }

    /// Resample a whole signal; samples outside it count as zero.
    pub fn process(&self, input: &[f32], out: &mut Vec<f32>) {
        self.process_blocking_dc(input, out, false);
    }

    /// [`process`](Self::process), then (when `dc_block`) the analysis' one-pole DC blocker
    /// `y[j] = (x[j] − x[j−1]) + 0.995·y[j−1]` (the first output its own predecessor) on each
    /// output as it is made: the filter's serial chain then overlaps the dot products, where
    /// a pass of its own afterwards waits on it sample by sample. The same operations as
    /// `analysis::dc_block_from` after `process`, so the same bits.
    pub fn process_blocking_dc(&self, input: &[f32], out: &mut Vec<f32>, dc_block: bool) {
        let mut prev: Option<(f32, f32)> = None;
        let post = |v: f32| {
            if !dc_block {
                return v;
            }
            let (prev_in, prev_out) = prev.unwrap_or((v, 0.0));
            let y = crate::analysis::dc_block_step(v, prev_in, prev_out);
            prev = Some((v, y));
            y
        };
        out.clear();
        if self.up == self.down {
            out.extend(input.iter().copied().map(post));
            return;
        }
        out.resize(self.output_len(input.len()), 0.0);
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx") {
                // SAFETY: the CPU supports AVX (checked above).
                unsafe { self.run_avx(input, out, post) };
                return;
            }
        }
        self.run(input, out, dot, post);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn run_avx(&self, input: &[f32], out: &mut [f32], post: impl FnMut(f32) -> f32) {
        // SAFETY (closure): only reached on CPUs with AVX; `run` passes equal lengths that are
        // a multiple of 16 (the taps).
        self.run(input, out, |a, b| unsafe { x86::dot16_avx(a, b) }, post);
    }

    /// Calls `visit(start, row)` for outputs 0..n: the input index of the output's first
    /// window sample (may be before 0 or run past the end) and the start of its coefficient row.
    /// Output j sits at input position j·down/up = base + num/up; stepped incrementally.
    fn windows(&self, n: usize, mut visit: impl FnMut(isize, usize)) {
        let (step_base, step_num) = ((self.down / self.up) as usize, self.down % self.up);
        let exact = self.phases as u64 == self.up;
        let (mut base, mut num) = (0usize, 0u64);
        for _ in 0..n {
            let p = if exact {
                num as usize
            } else {
                ((num * self.phases as u64 + self.up / 2) / self.up) as usize
            };
            let (b, p) = if p == self.phases { (base + 1, 0) } else { (base, p) };
            visit(b as isize + 1 - self.half as isize, p * self.taps);
            base += step_base;
            num += step_num;
            if num >= self.up {
                num -= self.up;
                base += 1;
            }
        }
    }

    /// The polyphase loop. Windows that lie inside the input are read in place; only the
    /// few at either edge are copied into a zero-padded scratch window.
    #[inline(always)]
    fn run(
        &self,
        input: &[f32],
        out: &mut [f32],
        kernel: impl Fn(&[f32], &[f32]) -> f32,
        mut post: impl FnMut(f32) -> f32,
    ) {
        let taps = self.taps;
        let mut edge = vec![0.0f32; taps];
        let mut one = |y: &mut f32, start: isize, row: usize| {
            let coeffs = &self.table[row..row + taps];
            *y = post(if start >= 0 && start as usize + taps <= input.len() {
                kernel(&input[start as usize..start as usize + taps], coeffs)
            } else {
                for (k, v) in edge.iter_mut().enumerate() {
                    let j = start + k as isize;
                    *v = if j >= 0 && (j as usize) < input.len() { input[j as usize] } else { 0.0 };
                }
                kernel(&edge, coeffs)
            });
        };
        if self.pattern.is_empty() {
            let mut ys = out.iter_mut();
            self.windows(ys.len(), |start, row| {
                if let Some(y) = ys.next() {
                    one(y, start, row)
                }
            });
            return;
        }
        // Period by period through the tabulated windows.
        let mut period_start = 0isize;
        for ys in out.chunks_mut(self.pattern.len()) {
            for (y, &(offset, row)) in ys.iter_mut().zip(&self.pattern) {
                one(y, period_start + offset, row);
            }
            period_start += self.pattern_step;
        }
    }
}

/// Dot product in sixteen lanes (element i goes to lane i mod 16), reduced by a fixed tree
/// (lanes i and i+8, then i and i+4, i and i+2, i and i+1) and then the tail added in
/// order. The SIMD paths (AVX or SSE natively, simd128 in WASM) perform exactly these IEEE
/// operations, so every target produces the same bits as [`dot_scalar`].
#[inline]
pub fn dot(a: &[f32], b: &[f32]) -> f32 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU supports AVX (checked above); slices have equal length.
            return unsafe { x86::dot_avx(a, b) };
        }
        // SAFETY: SSE2 is part of x86_64; slices have equal length.
        return unsafe { x86::dot_sse(a, b) };
    }
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    {
        return wasm::dot_simd128(a, b);
    }
    #[allow(unreachable_code)]
    dot_scalar(a, b)
}

/// The reference [`dot`]: the same lanes and reduction tree, one float at a time.
pub fn dot_scalar(a: &[f32], b: &[f32]) -> f32 {
    let n = a.len().min(b.len());
    let mut acc = [0.0f32; 16];
    let body = n / 16 * 16;
    for (x, y) in a[..body].chunks_exact(16).zip(b[..body].chunks_exact(16)) {
        for i in 0..16 {
            acc[i] += x[i] * y[i];
        }
    }
    let mut s8 = [0.0f32; 8];
    for i in 0..8 {
        s8[i] = acc[i] + acc[i + 8];
    }
    let mut s4 = [0.0f32; 4];
    for i in 0..4 {
        s4[i] = s8[i] + s8[i + 4];
    }
    let s2 = [s4[0] + s4[2], s4[1] + s4[3]];
    s2[0] + s2[1] + tail(&a[body..n], &b[body..n])
}

#[inline(always)]
fn tail(a: &[f32], b: &[f32]) -> f32 {
    let mut t = 0.0f32;
    for (x, y) in a.iter().zip(b) {
        t += x * y;
    }
    t
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

    /// The first `body` products (a multiple of 16): lanes 0–7 and 8–15 in two 256-bit
    /// accumulators, then lanes i and i + 8 added (the first step of the tree).
    #[inline]
    #[target_feature(enable = "avx")]
    unsafe fn lanes_avx(pa: *const f32, pb: *const f32, body: usize) -> __m128 {
        let mut lo = _mm256_setzero_ps();
        let mut hi = _mm256_setzero_ps();
        let mut i = 0;
        while i < body {
            lo = _mm256_add_ps(lo, _mm256_mul_ps(_mm256_loadu_ps(pa.add(i)), _mm256_loadu_ps(pb.add(i))));
            hi = _mm256_add_ps(
                hi,
                _mm256_mul_ps(_mm256_loadu_ps(pa.add(i + 8)), _mm256_loadu_ps(pb.add(i + 8))),
            );
            i += 16;
        }
        let s8 = _mm256_add_ps(lo, hi);
        _mm_add_ps(_mm256_castps256_ps128(s8), _mm256_extractf128_ps(s8, 1))
    }

    /// Lanes 0–7 and 8–15 in two 256-bit accumulators.
    #[inline]
    #[target_feature(enable = "avx")]
    pub unsafe fn dot_avx(a: &[f32], b: &[f32]) -> f32 {
        let body = a.len() / 16 * 16;
        finish(lanes_avx(a.as_ptr(), b.as_ptr(), body)) + super::tail(&a[body..], &b[body..])
    }

    /// [`dot_avx`] for lengths that are a multiple of 16 (no tail loop): the same operations,
    /// down to the final `+ 0.0` of the empty tail.
    #[inline]
    #[target_feature(enable = "avx")]
    pub unsafe fn dot16_avx(a: &[f32], b: &[f32]) -> f32 {
        debug_assert!(a.len() == b.len() && a.len().is_multiple_of(16));
        finish(lanes_avx(a.as_ptr(), b.as_ptr(), a.len().min(b.len()) / 16 * 16)) + 0.0
    }

    /// Lanes 0–3, 4–7, 8–11, 12–15 in four 128-bit accumulators.
    #[target_feature(enable = "sse2")]
    pub unsafe fn dot_sse(a: &[f32], b: &[f32]) -> f32 {
        let body = a.len() / 16 * 16;
        let (pa, pb) = (a.as_ptr(), b.as_ptr());
        let mut acc = [_mm_setzero_ps(); 4];
        let mut i = 0;
        while i < body {
            for (j, v) in acc.iter_mut().enumerate() {
                *v = _mm_add_ps(
                    *v,
                    _mm_mul_ps(_mm_loadu_ps(pa.add(i + 4 * j)), _mm_loadu_ps(pb.add(i + 4 * j))),
                );
            }
            i += 16;
        }
        let s4 = _mm_add_ps(_mm_add_ps(acc[0], acc[2]), _mm_add_ps(acc[1], acc[3]));
        finish(s4) + super::tail(&a[body..], &b[body..])
    }

    /// (s4[0] + s4[2]) + (s4[1] + s4[3]).
    #[inline(always)]
    unsafe fn finish(s4: __m128) -> f32 {
        let s2 = _mm_add_ps(s4, _mm_movehl_ps(s4, s4));
        let s1 = _mm_add_ss(s2, _mm_shuffle_ps(s2, s2, 1));
        _mm_cvtss_f32(s1)
    }
}

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod wasm {
    use core::arch::wasm32::*;

    pub fn dot_simd128(a: &[f32], b: &[f32]) -> f32 {
        let body = a.len() / 16 * 16;
        let mut acc = [f32x4_splat(0.0); 4];
        for (x, y) in a[..body].chunks_exact(16).zip(b[..body].chunks_exact(16)) {
            for (j, v) in acc.iter_mut().enumerate() {
                // SAFETY: each chunk holds 16 floats, so 4·j .. 4·j + 4 is in bounds;
                // v128_load has no alignment requirement.
                let (xa, ya) = unsafe {
                    (
                        v128_load(x.as_ptr().add(4 * j) as *const v128),
                        v128_load(y.as_ptr().add(4 * j) as *const v128),
                    )
                };
                *v = f32x4_add(*v, f32x4_mul(xa, ya));
            }
        }
        let s4 = f32x4_add(f32x4_add(acc[0], acc[2]), f32x4_add(acc[1], acc[3]));
        let s2 = [
            f32x4_extract_lane::<0>(s4) + f32x4_extract_lane::<2>(s4),
            f32x4_extract_lane::<1>(s4) + f32x4_extract_lane::<3>(s4),
        ];
        s2[0] + s2[1] + super::tail(&a[body..], &b[body..])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tone(rate: u32, f_hz: f64, n: usize) -> Vec<f32> {
        (0..n).map(|i| (2.0 * std::f64::consts::PI * f_hz * i as f64 / rate as f64).sin() as f32).collect()
    }

    fn rms(x: &[f32]) -> f64 {
        (x.iter().map(|&v| (v as f64).powi(2)).sum::<f64>() / x.len() as f64).sqrt()
    }

    #[test]
    fn passband_tones_keep_their_level_and_frequency() {
        for &rate in &[8_000u32, 16_000, 22_050, 44_100, 48_000, 96_000] {
            let r = Resampler::new(rate, 10_000, (0.45 * rate as f64).min(4_000.0)).unwrap();
            for &f in &[200.0, 1_000.0, 3_000.0, 3_500.0] {
                if f >= rate as f64 / 2.0 - 100.0 {
                    continue;
                }
                let x = tone(rate, f, rate as usize / 2);
                let mut y = Vec::new();
                r.process(&x, &mut y);
                let mid = &y[y.len() / 4..3 * y.len() / 4];
                let ref_tone = tone(10_000, f, y.len());
                // Compare against the ideal resampled tone, allowing for phase: level match.
                let gain = rms(mid) / rms(&ref_tone[y.len() / 4..3 * y.len() / 4]);
                assert!((gain - 1.0).abs() < 0.01, "rate {rate} f {f}: gain {gain}");
            }
        }
    }

    #[test]
    fn components_that_would_alias_into_the_band_are_removed() {
        // 7.5 kHz at 44.1 kHz would fold to 2.5 kHz at 10 kHz.
        let r = Resampler::new(44_100, 10_000, 4_000.0).unwrap();
        let x = tone(44_100, 7_500.0, 44_100);
        let mut y = Vec::new();
        r.process(&x, &mut y);
        let level = rms(&y[1000..y.len() - 1000]);
        assert!(level < 10f64.powf(-60.0 / 20.0), "alias level {level}");
    }

    #[test]
    fn output_length_matches_duration() {
        let r = Resampler::new(44_100, 10_000, 4_000.0).unwrap();
        assert_eq!(r.output_len(44_100), 10_000);
        assert_eq!(r.output_len(1), 1);
        let r = Resampler::new(10_000, 10_000, 4_000.0).unwrap();
        let mut y = Vec::new();
        r.process(&[1.0, 2.0], &mut y);
        assert_eq!(y, vec![1.0, 2.0]);
    }

    #[test]
    fn constant_stays_constant() {
        let r = Resampler::new(48_000, 10_000, 4_000.0).unwrap();
        let x = vec![0.5f32; 48_000];
        let mut y = Vec::new();
        r.process(&x, &mut y);
        for &v in &y[200..y.len() - 200] {
            assert!((v - 0.5).abs() < 1e-5, "{v}");
        }
    }

    #[test]
    fn every_dot_product_path_gives_the_same_bits() {
        let a: Vec<f32> =
            (0..203).map(|i| ((i * 7919 % 1000) as f32 / 997.0 - 0.5) * 1e3f32.powi(i % 3)).collect();
        let b: Vec<f32> = (0..203).map(|i| (i * 104_729 % 1000) as f32 / 991.0 - 0.5).collect();
        for n in [0usize, 1, 15, 16, 17, 96, 203] {
            let want = dot_scalar(&a[..n], &b[..n]);
            assert_eq!(dot(&a[..n], &b[..n]).to_bits(), want.to_bits(), "n = {n}");
            #[cfg(target_arch = "x86_64")]
            {
                // SAFETY: SSE2 is baseline on x86_64.
                assert_eq!(
                    unsafe { x86::dot_sse(&a[..n], &b[..n]) }.to_bits(),
                    want.to_bits(),
                    "sse n = {n}"
                );
                if std::arch::is_x86_feature_detected!("avx") {
                    // SAFETY: checked above.
                    assert_eq!(
                        unsafe { x86::dot_avx(&a[..n], &b[..n]) }.to_bits(),
                        want.to_bits(),
                        "avx n = {n}"
                    );
                }
            }
            let naive: f64 = a[..n].iter().zip(&b[..n]).map(|(x, y)| *x as f64 * *y as f64).sum();
            assert!((want as f64 - naive).abs() <= 1e-4 * (1.0 + naive.abs()), "n = {n}: {want} vs {naive}");
        }
    }

    /// The tabulated fast path must compute exactly what stepping the phase output by output does.
    #[test]
    fn tabulated_windows_give_the_stepped_bits() {
        let x: Vec<f32> = (0..30_011).map(|i| ((i * 7919 % 2003) as f32 / 1001.0 - 1.0) * 0.8).collect();
        for (fin, fout, pass) in [
            (44_100, 10_000, 4_000.0),
            (48_000, 10_000, 4_000.0),
            (10_000, 5_000, 2_000.0),
            (8_000, 10_000, 3_600.0),
        ] {
            let r = Resampler::new(fin, fout, pass).unwrap();
            assert!(!r.pattern.is_empty());
            let mut got = Vec::new();
            r.process(&x, &mut got);
            let mut want = Vec::new();
            r.windows(got.len(), |start, row| {
                let window: Vec<f32> = (0..r.taps as isize)
                    .map(|k| usize::try_from(start + k).ok().and_then(|j| x.get(j)).copied().unwrap_or(0.0))
                    .collect();
                want.push(dot_scalar(&window, &r.table[row..row + r.taps]));
            });
            assert_eq!(got.len(), want.len());
            for (j, (g, w)) in got.iter().zip(&want).enumerate() {
                assert_eq!(g.to_bits(), w.to_bits(), "{fin}→{fout} output {j}");
            }
        }
    }

    #[test]
    fn odd_rates_work() {
        let r = Resampler::new(44_057, 10_000, 4_000.0).unwrap();
        let x = tone(44_057, 1_000.0, 44_057);
        let mut y = Vec::new();
        r.process(&x, &mut y);
        assert_eq!(y.len(), 10_000);
        let gain = rms(&y[2000..8000]) / (0.5f64).sqrt();
        assert!((gain - 1.0).abs() < 0.01, "{gain}");
    }
}
