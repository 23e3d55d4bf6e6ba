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
//! assembled by [`compact_plan`] from a few of rustfft's scalar building blocks instead: the
//! planner links a specialised algorithm for every length it could ever be asked for, most
//! of the module's size, while the analysis only ever asks for lengths 2^a·3^b.

use rustfft::algorithm::{BluesteinsAlgorithm, MixedRadix, Radix3, Radix4};
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftDirection};
use std::sync::Arc;

/// The transform of length `n` used on this target (see the module notes).
fn plan(n: usize, direction: FftDirection) -> Arc<dyn Fft<f32>> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        rustfft::FftPlanner::<f32>::new().plan_fft(n, direction)
    }
    #[cfg(target_arch = "wasm32")]
    {
        compact_plan(n, direction)
    }
}

/// A transform of any length `n ≥ 1` from three algorithms only: radix-4 for powers of two,
/// radix-3 for powers of three, their mixed-radix product for 2^a·3^b, and Bluestein's
/// algorithm (over a power of two) for every other length.
pub fn compact_plan(n: usize, direction: FftDirection) -> Arc<dyn Fft<f32>> {
    let (mut twos, mut threes) = (n.max(1), 1usize);
    while twos % 3 == 0 {
        twos /= 3;
        threes *= 3;
    }
    if twos.is_power_of_two() {
        let pow2: Arc<dyn Fft<f32>> = Arc::new(Radix4::new(twos, direction));
        if threes == 1 {
            return pow2;
        }
        let pow3: Arc<dyn Fft<f32>> = Arc::new(Radix3::new(threes, direction));
        if twos == 1 {
            return pow3;
        }
        return Arc::new(MixedRadix::new(pow3, pow2));
    }
    let inner = Arc::new(Radix4::new((2 * n - 1).next_power_of_two(), direction));
    Arc::new(BluesteinsAlgorithm::new(n, inner))
}

/// A pair transform of one length; owns its plans and buffers.
pub struct RealPairFft {
    forward: Arc<dyn Fft<f32>>,
    inverse: Arc<dyn Fft<f32>>,
    buf: Vec<Complex<f32>>,
    scratch: Vec<Complex<f32>>,
}

impl RealPairFft {
    pub fn new(n: usize) -> Self {
        let forward = plan(n, FftDirection::Forward);
        let inverse = plan(n, FftDirection::Inverse);
        let scratch_len = forward.get_inplace_scratch_len().max(inverse.get_inplace_scratch_len());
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
        self.forward.process_with_scratch(&mut self.buf, &mut self.scratch);
    }

    /// After [`forward`](Self::forward): bin k (0 ≤ k ≤ N/2) of signal a and of signal b.
    #[inline]
    pub fn split(&self, k: usize) -> (Complex<f32>, Complex<f32>) {
        let n = self.buf.len();
        let z = self.buf[k];
        let zc = self.buf[if k == 0 { 0 } else { n - k }].conj();
        let a = (z + zc) * 0.5;
        let d = (z - zc) * 0.5;
        (a, Complex::new(d.im, -d.re))
    }

    /// After [`forward`](Self::forward): replace the buffer by the (unnormalised) inverse
    /// transforms of the power spectra |A|² (real part) and |B|² (imaginary part) — that is,
    /// the circular autocorrelations of a and b, times N.
    pub fn autocorrelate(&mut self) {
        let n = self.buf.len();
        for k in 0..=n / 2 {
            let (a, b) = self.split(k);
            // Writing bin k (≤ N/2) never clobbers a bin a later split still reads (k' and N−k' ≥ N/2).
            self.buf[k] = Complex::new(a.norm_sqr(), b.norm_sqr());
        }
        for k in n / 2 + 1..n {
            self.buf[k] = self.buf[n - k];
        }
        self.inverse.process_with_scratch(&mut self.buf, &mut self.scratch);
    }

    /// The buffer after [`autocorrelate`](Self::autocorrelate).
    pub fn output(&self) -> &[Complex<f32>] {
        &self.buf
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

    /// The WASM transforms, checked here natively against the naive DFT for every kind of
    /// length they are built for (powers of two and three, their products, and others).
    #[test]
    fn compact_plans_match_the_naive_dft() {
        for n in [1usize, 2, 3, 8, 27, 96, 108, 128, 144, 256, 384, 512, 768, 100, 1000] {
            let x: Vec<f32> = (0..n).map(|i| ((i * 7919 % 613) as f32 / 306.0 - 1.0) * 0.9).collect();
            let mut buf: Vec<Complex<f32>> = x.iter().map(|&v| Complex::new(v, 0.0)).collect();
            compact_plan(n, FftDirection::Forward).process(&mut buf);
            let scale = (n as f64).sqrt();
            for (k, got) in buf.iter().enumerate() {
                let want = naive(&x, n, k);
                let err = ((got.re as f64 - want.re).powi(2) + (got.im as f64 - want.im).powi(2)).sqrt();
                assert!(err < 2e-6 * scale * scale.max(4.0), "n {n} bin {k}: {got} vs {want}");
            }
            let mut back = buf.clone();
            compact_plan(n, FftDirection::Inverse).process(&mut back);
            for (i, (b, &v)) in back.iter().zip(&x).enumerate() {
                assert!(
                    (b.re / n as f32 - v).abs() < 1e-5 && (b.im / n as f32).abs() < 1e-5,
                    "n {n} sample {i}"
                );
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
