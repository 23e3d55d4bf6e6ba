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
        // still reads (those are above k). The operations of `split`.
        for (k, z) in low.iter_mut().enumerate().skip(1) {
            let zc = if k == n - k { *z } else { high[n - k - (n / 2 + 1)] }.conj();
            let a = (*z + zc) * 0.5;
            let d = (*z - zc) * 0.5;
            *z = power((a, Complex::new(d.im, -d.re)));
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
