//! Two real signals through one complex FFT.
//!
//! Packing `a + i·b` and separating the halves of the spectrum with the conjugate
//! symmetry of real signals (`A[k] = (Z[k] + Z*[N−k]) / 2`, `B[k] = (Z[k] − Z*[N−k]) / 2i`)
//! costs one complex transform for two real ones — the pitch tracker, the frame features
//! and the pulse moments all transform many short real frames, so this halves their FFT
//! work. The inverse does the same for two real, even spectra (power spectra), whose
//! inverse transforms are real: `IFFT(P + i·Q) = p + i·q`.
//!
//! Natively the transforms come from rustfft's planner (AVX/SSE kernels). In WASM they are
//! [`crate::stockham`]'s small mixed-radix FFT instead: rustfft's algorithms link every
//! butterfly they could pick, three times over (`dyn Fft`), most of the module's FFT size,
//! while the analysis only asks for a few lengths 2^a·3^b.

use crate::stockham::{StockhamFft, C4, F4};
use rustfft::num_complex::Complex;
use rustfft::FftDirection;

/// The transform of one length and direction used on this target (see the module notes).
struct Plan {
    #[cfg(not(target_arch = "wasm32"))]
    fft: std::sync::Arc<dyn rustfft::Fft<f32>>,
    #[cfg(target_arch = "wasm32")]
    fft: crate::stockham::StockhamFft,
}

impl Plan {
    fn new(n: usize, direction: FftDirection) -> Plan {
        #[cfg(not(target_arch = "wasm32"))]
        let fft = rustfft::FftPlanner::<f32>::new().plan_fft(n, direction);
        #[cfg(target_arch = "wasm32")]
        let fft = crate::stockham::StockhamFft::new(n, direction);
        Plan { fft }
    }

    fn scratch_len(&self) -> usize {
        #[cfg(not(target_arch = "wasm32"))]
        return self.fft.get_inplace_scratch_len();
        #[cfg(target_arch = "wasm32")]
        return self.fft.scratch_len();
    }

    fn process(&self, buf: &mut [Complex<f32>], scratch: &mut [Complex<f32>]) {
        self.process_prefix(buf, scratch, buf.len());
    }

    /// `process`, when only bins `0..n_out` are wanted (the rest of `buf` is then unspecified).
    fn process_prefix(&self, buf: &mut [Complex<f32>], scratch: &mut [Complex<f32>], n_out: usize) {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let _ = n_out;
            self.fft.process_with_scratch(buf, scratch);
        }
        #[cfg(target_arch = "wasm32")]
        self.fft.process_prefix(buf, scratch, n_out);
    }
}

/// Bin k of the two real signals a and b of a pair transform, from its bin k (`z`) and the
/// conjugate of its bin N − k (`zc`): A = (z + zc) / 2, B = (z − zc) / 2i.
#[inline]
fn separate(z: Complex<f32>, zc: Complex<f32>) -> (Complex<f32>, Complex<f32>) {
    let a = (z + zc) * 0.5;
    let d = (z - zc) * 0.5;
    (a, Complex::new(d.im, -d.re))
}

/// A pair transform of one length; owns its plans and buffers.
pub struct RealPairFft {
    forward: Plan,
    inverse: Plan,
    buf: Vec<Complex<f32>>,
    scratch: Vec<Complex<f32>>,
}

impl RealPairFft {
    pub fn new(n: usize) -> Self {
        let forward = Plan::new(n, FftDirection::Forward);
        let inverse = Plan::new(n, FftDirection::Inverse);
        let scratch_len = forward.scratch_len().max(inverse.scratch_len());
        RealPairFft {
            forward,
            inverse,
            buf: vec![Complex::new(0.0, 0.0); n],
            scratch: vec![Complex::new(0.0, 0.0); scratch_len],
        }
    }

    pub fn len(&self) -> usize {
        self.buf.len()
    }

    pub fn is_empty(&self) -> bool {
        self.buf.is_empty()
    }

    /// The buffer to fill: real parts take signal a, imaginary parts signal b (zero-padded).
    pub fn input(&mut self) -> &mut [Complex<f32>] {
        &mut self.buf
    }

    /// Transform the input in place.
    pub fn forward(&mut self) {
        self.forward.process(&mut self.buf, &mut self.scratch);
    }

    /// After [`forward`](Self::forward): bin k (0 ≤ k ≤ N/2) of signal a and of signal b.
    #[inline]
    pub fn split(&self, k: usize) -> (Complex<f32>, Complex<f32>) {
        let n = self.buf.len();
        separate(self.buf[k], self.buf[if k == 0 { 0 } else { n - k }].conj())
    }

    /// After [`forward`](Self::forward): replace the buffer by the (unnormalised) inverse
    /// transforms of the power spectra |A|² (real part) and |B|² (imaginary part) — that is,
    /// the circular autocorrelations of a and b, times N.
    pub fn autocorrelate(&mut self) {
        let n = self.buf.len();
        self.autocorrelate_inspecting(n, |_| ());
    }

    /// [`autocorrelate`](Self::autocorrelate) for lags `0..lags` only (the rest of the output
    /// is unspecified), showing `inspect` the power spectra on the way: bins 0 ≤ k ≤ N/2,
    /// |A|² in the real parts and |B|² in the imaginary ones.
    pub fn autocorrelate_inspecting(&mut self, lags: usize, inspect: impl FnOnce(&[Complex<f32>])) {
        let n = self.buf.len();
        let power = |(a, b): (Complex<f32>, Complex<f32>)| Complex::new(a.norm_sqr(), b.norm_sqr());
        self.buf[0] = power(self.split(0));
        let (low, high) = self.buf.split_at_mut(n / 2 + 1);
        // Bin k (1 ≤ k ≤ N/2) pairs with bin N − k: in `high` (at N − k − N/2 − 1) but for
        // k = N/2, which pairs with itself. Writing bin k never clobbers a bin a later k
        // still reads (those are above k).
        for (k, z) in low.iter_mut().enumerate().skip(1) {
            let zc = if k == n - k { *z } else { high[n - k - (n / 2 + 1)] }.conj();
            *z = power(separate(*z, zc));
        }
        inspect(&self.buf[..=n / 2]);
        for k in n / 2 + 1..n {
            self.buf[k] = self.buf[n - k];
        }
        self.inverse.process_prefix(&mut self.buf, &mut self.scratch, lags);
    }

    /// The buffer after [`autocorrelate`](Self::autocorrelate).
    pub fn output(&self) -> &[Complex<f32>] {
        &self.buf
    }
}

/// Four pair transforms at once (eight real signals per call), for the pitch tracker's and
/// the frame features' many short frames: natively four [`RealPairFft`]s ([`PairsX4`]); in
/// WASM one batch of the Stockham FFT whose four SIMD lanes are the four pairs
/// ([`LanesX4`]). A single transform keeps a lane busy only where the compiler finds four
/// independent floats, and shuffles between split and interleaved numbers on the way; four
/// side by side fill every lane of every butterfly. Each pair gets the bits a
/// [`RealPairFft`] gives it on the same target.
#[cfg(not(target_arch = "wasm32"))]
pub type RealPairFftX4 = PairsX4;
#[cfg(target_arch = "wasm32")]
pub type RealPairFftX4 = LanesX4;

/// [`RealPairFftX4`] as four [`RealPairFft`]s (the native one).
pub struct PairsX4 {
    pairs: Vec<RealPairFft>,
    /// Which pairs hold input this round: the others are not transformed.
    used: [bool; 4],
}

impl PairsX4 {
    pub fn new(n: usize) -> Self {
        PairsX4 { pairs: (0..4).map(|_| RealPairFft::new(n)).collect(), used: [false; 4] }
    }

    /// Puts signal `a` in the real part and `b` in the imaginary part of pair `lane` (< 4),
    /// zero-padded; an absent signal is zeros.
    pub fn set(&mut self, lane: usize, a: Option<&[f32]>, b: Option<&[f32]>) {
        self.used[lane] = a.is_some() || b.is_some();
        let (a, b) = (a.unwrap_or(&[]), b.unwrap_or(&[]));
        for (k, z) in self.pairs[lane].input().iter_mut().enumerate() {
            *z = Complex::new(a.get(k).copied().unwrap_or(0.0), b.get(k).copied().unwrap_or(0.0));
        }
    }

    /// Sets pair `lane` (< 4) element by element: `element(k)` is (a[k], b[k]) for k < N.
    pub fn set_with(&mut self, lane: usize, mut element: impl FnMut(usize) -> (f32, f32)) {
        self.used[lane] = true;
        for (k, z) in self.pairs[lane].input().iter_mut().enumerate() {
            let (a, b) = element(k);
            *z = Complex::new(a, b);
        }
    }

    /// Transforms every pair in place (then [`split`](Self::split) reads the spectra).
    pub fn forward(&mut self) {
        for (pair, &used) in self.pairs.iter_mut().zip(&self.used) {
            if used {
                pair.forward();
            }
        }
    }

    /// After [`forward`](Self::forward): [`RealPairFft::split`] of pair `lane`.
    #[inline]
    pub fn split(&self, lane: usize, k: usize) -> (Complex<f32>, Complex<f32>) {
        self.pairs[lane].split(k)
    }

    /// [`RealPairFft::forward`] then [`RealPairFft::autocorrelate_inspecting`] on every pair:
    /// `inspect(lane, power)` sees each pair's power spectra (|A|² real, |B|² imaginary, bins
    /// 0..=N/2); afterwards [`autocorrelation`](Self::autocorrelation) reads lags `0..lags`.
    pub fn autocorrelate_inspecting(&mut self, lags: usize, mut inspect: impl FnMut(usize, &[Complex<f32>])) {
        for (lane, pair) in self.pairs.iter_mut().enumerate() {
            if self.used[lane] {
                pair.forward();
                pair.autocorrelate_inspecting(lags, |power| inspect(lane, power));
            }
        }
    }

    /// After [`autocorrelate_inspecting`](Self::autocorrelate_inspecting): the first
    /// `out.len()` lags of signal `slot` (0 = a, 1 = b) of pair `lane`, times N.
    pub fn autocorrelation(&self, lane: usize, slot: usize, out: &mut [f32]) {
        for (v, z) in out.iter_mut().zip(self.pairs[lane].output()) {
            *v = if slot == 0 { z.re } else { z.im };
        }
    }
}

/// [`RealPairFftX4`] as one batch of [`StockhamFft`](crate::stockham::StockhamFft) (the WASM
/// one): lane j of every element is pair j. The same methods as [`PairsX4`], with the bits of
/// `RealPairFft` over the Stockham transform.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
pub struct LanesX4 {
    forward: StockhamFft,
    inverse: StockhamFft,
    re: Vec<F4>,
    im: Vec<F4>,
    scratch_re: Vec<F4>,
    scratch_im: Vec<F4>,
    /// One pair's power spectra, bins 0..=N/2, for the `inspect` callback.
    power: Vec<Complex<f32>>,
}

#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
impl LanesX4 {
    pub fn new(n: usize) -> Self {
        LanesX4 {
            forward: StockhamFft::new(n, FftDirection::Forward),
            inverse: StockhamFft::new(n, FftDirection::Inverse),
            re: vec![F4::default(); n],
            im: vec![F4::default(); n],
            scratch_re: vec![F4::default(); n],
            scratch_im: vec![F4::default(); n],
            power: vec![Complex::new(0.0, 0.0); n / 2 + 1],
        }
    }

    /// See [`PairsX4::set`]. Lanes are written a float at a time: slices, not per-element
    /// lookups, since this runs for every pitch frame.
    pub fn set(&mut self, lane: usize, a: Option<&[f32]>, b: Option<&[f32]>) {
        for (dst, src) in [(&mut self.re, a), (&mut self.im, b)] {
            let src = src.unwrap_or(&[]);
            let len = src.len().min(dst.len());
            let (head, tail) = dst.split_at_mut(len);
            for (d, &v) in head.iter_mut().zip(src) {
                d.0[lane] = v;
            }
            for d in tail {
                d.0[lane] = 0.0;
            }
        }
    }

    /// See [`PairsX4::set_with`].
    pub fn set_with(&mut self, lane: usize, mut element: impl FnMut(usize) -> (f32, f32)) {
        for (k, (r, i)) in self.re.iter_mut().zip(self.im.iter_mut()).enumerate() {
            (r.0[lane], i.0[lane]) = element(k);
        }
    }

    /// See [`PairsX4::forward`].
    pub fn forward(&mut self) {
        let n = self.re.len();
        self.forward.process_prefix_x4(
            &mut self.re,
            &mut self.im,
            &mut self.scratch_re,
            &mut self.scratch_im,
            n,
        );
    }

    /// See [`PairsX4::split`]: [`RealPairFft::split`] on lane `lane`.
    #[inline]
    pub fn split(&self, lane: usize, k: usize) -> (Complex<f32>, Complex<f32>) {
        let n = self.re.len();
        let at = |k: usize| Complex::new(self.re[k].0[lane], self.im[k].0[lane]);
        separate(at(k), at(if k == 0 { 0 } else { n - k }).conj())
    }

    /// See [`PairsX4::autocorrelate_inspecting`]: the separation and power spectra of
    /// [`RealPairFft::autocorrelate_inspecting`], on four lanes at once.
    pub fn autocorrelate_inspecting(&mut self, lags: usize, mut inspect: impl FnMut(usize, &[Complex<f32>])) {
        self.forward();
        let n = self.re.len();
        let power = |z: C4, zc: C4| {
            let (a, d) = ((z + zc) * 0.5, (z - zc) * 0.5);
            let b = C4 { re: d.im, im: -d.re };
            (a.re * a.re + a.im * a.im, b.re * b.re + b.im * b.im)
        };
        let conj = |z: C4| C4 { re: z.re, im: -z.im };
        let (re, im) = (&mut self.re, &mut self.im);
        // Bin k pairs with bin N − k, which is above N/2 (never yet overwritten) but for
        // k = 0 and k = N/2, which pair with themselves.
        for k in 0..=n / 2 {
            let z = C4 { re: re[k], im: im[k] };
            let m = if k == 0 { 0 } else { n - k };
            let zc = conj(C4 { re: re[m], im: im[m] });
            (re[k], im[k]) = power(z, zc);
        }
        for lane in 0..4 {
            for (k, p) in self.power.iter_mut().enumerate() {
                *p = Complex::new(re[k].0[lane], im[k].0[lane]);
            }
            inspect(lane, &self.power);
        }
        for k in n / 2 + 1..n {
            (re[k], im[k]) = (re[n - k], im[n - k]);
        }
        self.inverse.process_prefix_x4(re, im, &mut self.scratch_re, &mut self.scratch_im, lags);
    }

    /// See [`PairsX4::autocorrelation`].
    pub fn autocorrelation(&self, lane: usize, slot: usize, out: &mut [f32]) {
        let src = if slot == 0 { &self.re } else { &self.im };
        for (v, z) in out.iter_mut().zip(src) {
            *v = z.0[lane];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(x: &[f32], n: usize, k: usize) -> Complex<f64> {
        let mut acc = Complex::new(0.0, 0.0);
        for (j, &v) in x.iter().enumerate() {
            let ph = -2.0 * std::f64::consts::PI * (k * j) as f64 / n as f64;
            acc += Complex::new(ph.cos(), ph.sin()) * v as f64;
        }
        acc
    }

    #[test]
    fn split_matches_separate_transforms() {
        let n = 48;
        let a: Vec<f32> = (0..30).map(|i| (i as f32 * 0.7).sin()).collect();
        let b: Vec<f32> = (0..41).map(|i| (i as f32 * 0.31).cos() * 0.5 + 0.1).collect();
        let mut f = RealPairFft::new(n);
        for (k, z) in f.input().iter_mut().enumerate() {
            *z = Complex::new(a.get(k).copied().unwrap_or(0.0), b.get(k).copied().unwrap_or(0.0));
        }
        f.forward();
        for k in 0..=n / 2 {
            let (ga, gb) = f.split(k);
            let (wa, wb) = (naive(&a, n, k), naive(&b, n, k));
            assert!((ga.re as f64 - wa.re).abs() < 1e-4 && (ga.im as f64 - wa.im).abs() < 1e-4, "a bin {k}");
            assert!((gb.re as f64 - wb.re).abs() < 1e-4 && (gb.im as f64 - wb.im).abs() < 1e-4, "b bin {k}");
        }
    }

    /// The batch of four lanes (the WASM transform) agrees with four pair transforms: spectra,
    /// power spectra and autocorrelations, to float rounding (natively the pairs use rustfft).
    #[test]
    fn lanes_match_pairs() {
        for n in [128usize, 256, 384] {
            let signals: Vec<Vec<f32>> = (0..8)
                .map(|j| {
                    (0..n - 40 - 7 * j)
                        .map(|i| ((i * (j + 3)) as f32 * 0.37).sin() * (1.0 + j as f32))
                        .collect()
                })
                .collect();
            let (mut lanes, mut pairs) = (LanesX4::new(n), PairsX4::new(n));
            for lane in 0..4 {
                let (a, b) =
                    (Some(&signals[2 * lane][..]), (lane != 2).then_some(&signals[2 * lane + 1][..]));
                lanes.set(lane, a, b);
                pairs.set(lane, a, b);
            }
            let peak = n as f32 * 8.0;
            let close = |x: Complex<f32>, y: Complex<f32>, what: &str| {
                assert!((x - y).norm() <= 2e-6 * peak * peak.log2(), "n {n} {what}: {x} vs {y}");
            };
            lanes.forward();
            pairs.forward();
            for lane in 0..4 {
                for k in 0..=n / 2 {
                    let (la, lb) = lanes.split(lane, k);
                    let (pa, pb) = pairs.split(lane, k);
                    close(la, pa, "spectrum a");
                    close(lb, pb, "spectrum b");
                }
            }
            for lane in 0..4 {
                let (a, b) =
                    (Some(&signals[2 * lane][..]), (lane != 2).then_some(&signals[2 * lane + 1][..]));
                lanes.set(lane, a, b);
                pairs.set(lane, a, b);
            }
            let (mut lp, mut pp) = (vec![Vec::new(); 4], vec![Vec::new(); 4]);
            lanes.autocorrelate_inspecting(90, |lane, p| lp[lane] = p.to_vec());
            pairs.autocorrelate_inspecting(90, |lane, p| pp[lane] = p.to_vec());
            for lane in 0..4 {
                assert_eq!(lp[lane].len(), pp[lane].len());
                let top = pp[lane].iter().map(|z| z.norm()).fold(1.0f32, f32::max);
                for (x, y) in lp[lane].iter().zip(&pp[lane]) {
                    assert!((x - y).norm() <= 1e-5 * top, "n {n} lane {lane} power: {x} vs {y}");
                }
                // Rounding is relative to the pair's larger signal (a zero one picks up the other's).
                let mut lag0 = [0.0f32; 1];
                pairs.autocorrelation(lane, 0, &mut lag0);
                for slot in 0..2 {
                    let (mut la, mut pa) = (vec![0.0; 90], vec![0.0; 90]);
                    lanes.autocorrelation(lane, slot, &mut la);
                    pairs.autocorrelation(lane, slot, &mut pa);
                    let top = pa[0].abs().max(lag0[0].abs());
                    for (lag, (x, y)) in la.iter().zip(&pa).enumerate() {
                        assert!(
                            (x - y).abs() <= 1e-5 * top,
                            "n {n} lane {lane} slot {slot} lag {lag}: {x} vs {y}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn autocorrelation_matches_direct_sum() {
        let n = 64;
        let a: Vec<f32> = (0..25).map(|i| (i as f32 * 0.9).sin()).collect();
        let b: Vec<f32> = (0..20).map(|i| 1.0 - i as f32 * 0.05).collect();
        let mut f = RealPairFft::new(n);
        for (k, z) in f.input().iter_mut().enumerate() {
            *z = Complex::new(a.get(k).copied().unwrap_or(0.0), b.get(k).copied().unwrap_or(0.0));
        }
        f.forward();
        f.autocorrelate();
        let out = f.output();
        for lag in 0..20 {
            let ra: f32 = (0..a.len().saturating_sub(lag)).map(|i| a[i] * a[i + lag]).sum();
            let rb: f32 = (0..b.len().saturating_sub(lag)).map(|i| b[i] * b[i + lag]).sum();
            assert!((out[lag].re / n as f32 - ra).abs() < 1e-3, "a lag {lag}");
            assert!((out[lag].im / n as f32 - rb).abs() < 1e-3, "b lag {lag}");
        }
    }
}
