//! A small mixed-radix FFT (Stockham autosort), the transform of the WASM build.
//!
//! The browser module is sized by what it links: rustfft's algorithms reach its kernels
//! through `dyn Fft`, which links all three process methods of every butterfly a plan
//! could pick — about 40 KiB of the gzipped module. The analysis asks for a handful of
//! lengths 2^a·3^b (powers of two for the pulse and frame spectra, 2^a·3 for the pitch
//! autocorrelation), which this file transforms with radix-4, -2 and -3 passes; any other
//! prime factor gets a direct O(p²) butterfly, so every length ≥ 1 works.
//!
//! Each pass of radix `r` reads a sequence of length `len` at stride `stride` and writes
//! its `r` sub-transforms interleaved (the Stockham ordering), so no bit-reversal pass is
//! needed: `y[q + stride·(r·p + u)] = ω_len^(p·u) · Σ_t x[q + stride·(p + t·len/r)] · ω_r^(t·u)`.
//! Passes alternate between the buffer and the scratch; an odd count ends with one copy.

use rustfft::num_complex::Complex;
use rustfft::FftDirection;

type C = Complex<f32>;

/// One pass: its radix, the sub-sequence length it splits and where its twiddles start.
#[derive(Clone, Debug)]
struct Pass {
    radix: usize,
    len: usize,
    stride: usize,
    /// Index into `twiddles` of ω_len^(p·u) for p < len/radix, u in 1..radix (row p).
    twiddle_at: usize,
}

/// A planned transform of one length and direction; owns its twiddle tables.
#[derive(Clone, Debug)]
pub struct StockhamFft {
    n: usize,
    forward: bool,
    passes: Vec<Pass>,
    twiddles: Vec<C>,
    /// ω_r^k (k < r) of each pass with a radix above 4, in pass order.
    roots: Vec<C>,
}

/// e^(∓2πi·k/n): the forward transform's kernel (minus) or the inverse's (plus), in f64.
fn root(k: usize, n: usize, forward: bool) -> C {
    let phase = 2.0 * std::f64::consts::PI * (k % n) as f64 / n as f64;
    let im = if forward { -phase.sin() } else { phase.sin() };
    C::new(phase.cos() as f32, im as f32)
}

impl StockhamFft {
    /// The transform of length `n` (0 is treated as 1).
    pub fn new(n: usize, direction: FftDirection) -> StockhamFft {
        let n = n.max(1);
        let forward = direction == FftDirection::Forward;
        // Radices: 4s (one 2 if the power of two is odd), 3s, then any other primes.
        let mut radices = Vec::new();
        let mut rest = n;
        while rest.is_multiple_of(4) {
            radices.push(4);
            rest /= 4;
        }
        if rest.is_multiple_of(2) {
            radices.push(2);
            rest /= 2;
        }
        let mut p = 3;
        while rest > 1 {
            if p * p > rest {
                radices.push(rest); // what is left is prime
                break;
            }
            while rest.is_multiple_of(p) {
                radices.push(p);
                rest /= p;
            }
            p += 2;
        }
        let (mut passes, mut twiddles, mut roots) = (Vec::new(), Vec::new(), Vec::new());
        let (mut len, mut stride) = (n, 1);
        for &radix in &radices {
            let m = len / radix;
            let twiddle_at = twiddles.len();
            for p in 0..m {
                for u in 1..radix {
                    twiddles.push(root(p * u, len, forward));
                }
            }
            passes.push(Pass { radix, len, stride, twiddle_at });
            len = m;
            stride *= radix;
        }
        for pass in &passes {
            if pass.radix > 4 {
                roots.extend((0..pass.radix).map(|k| root(k, pass.radix, forward)));
            }
        }
        StockhamFft { n, forward, passes, twiddles, roots }
    }

    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        false
    }

    /// Scratch `process` needs (the length of the transform).
    pub fn scratch_len(&self) -> usize {
        self.n
    }

    /// Transforms `buf` (length `len()`) in place, unnormalised, using `scratch`
    /// (at least `scratch_len()` long).
    pub fn process(&self, buf: &mut [C], scratch: &mut [C]) {
        let n = self.n;
        assert!(buf.len() == n && scratch.len() >= n, "FFT buffer lengths");
        let scratch = &mut scratch[..n];
        let mut in_buf = true;
        let mut roots_at = 0;
        for pass in &self.passes {
            let (x, y): (&[C], &mut [C]) =
                if in_buf { (&*buf, &mut *scratch) } else { (&*scratch, &mut *buf) };
            match pass.radix {
                4 => self.radix4(pass, x, y),
                2 => self.radix2(pass, x, y),
                3 => self.radix3(pass, x, y),
                r => {
                    self.generic(pass, &self.roots[roots_at..roots_at + r], x, y);
                    roots_at += r;
                }
            }
            in_buf = !in_buf;
        }
        if !in_buf {
            buf.copy_from_slice(scratch);
        }
    }

    fn radix2(&self, pass: &Pass, x: &[C], y: &mut [C]) {
        let (m, s) = (pass.len / 2, pass.stride);
        let tw = &self.twiddles[pass.twiddle_at..pass.twiddle_at + m];
        for (p, &w) in tw.iter().enumerate() {
            let (x0, x1) = (&x[s * p..s * p + s], &x[s * (p + m)..s * (p + m) + s]);
            let (y01, _) = y[s * 2 * p..].split_at_mut(2 * s);
            let (y0, y1) = y01.split_at_mut(s);
            for q in 0..s {
                let (a, b) = (x0[q], x1[q]);
                y0[q] = a + b;
                y1[q] = (a - b) * w;
            }
        }
    }

    fn radix4(&self, pass: &Pass, x: &[C], y: &mut [C]) {
        let (m, s) = (pass.len / 4, pass.stride);
        let tw = &self.twiddles[pass.twiddle_at..pass.twiddle_at + 3 * m];
        let forward = self.forward;
        for p in 0..m {
            let (w1, w2, w3) = (tw[3 * p], tw[3 * p + 1], tw[3 * p + 2]);
            let x0 = &x[s * p..s * p + s];
            let x1 = &x[s * (p + m)..s * (p + m) + s];
            let x2 = &x[s * (p + 2 * m)..s * (p + 2 * m) + s];
            let x3 = &x[s * (p + 3 * m)..s * (p + 3 * m) + s];
            let out = &mut y[s * 4 * p..s * 4 * p + 4 * s];
            let (y01, y23) = out.split_at_mut(2 * s);
            let (y0, y1) = y01.split_at_mut(s);
            let (y2, y3) = y23.split_at_mut(s);
            for q in 0..s {
                let (a0, a1, a2, a3) = (x0[q], x1[q], x2[q], x3[q]);
                let (t0, t1, t2) = (a0 + a2, a0 - a2, a1 + a3);
                let d = a1 - a3;
                // (a1 − a3)·ω_4: −i forward, +i inverse.
                let t3 = if forward { C::new(d.im, -d.re) } else { C::new(-d.im, d.re) };
                y0[q] = t0 + t2;
                y1[q] = (t1 + t3) * w1;
                y2[q] = (t0 - t2) * w2;
                y3[q] = (t1 - t3) * w3;
            }
        }
    }

    fn radix3(&self, pass: &Pass, x: &[C], y: &mut [C]) {
        let (m, s) = (pass.len / 3, pass.stride);
        let tw = &self.twiddles[pass.twiddle_at..pass.twiddle_at + 2 * m];
        // ω_3 = −1/2 ∓ i·√3/2; the ∓ sits in `h`.
        let h = if self.forward { -0.866_025_4_f32 } else { 0.866_025_4 };
        for p in 0..m {
            let (w1, w2) = (tw[2 * p], tw[2 * p + 1]);
            let x0 = &x[s * p..s * p + s];
            let x1 = &x[s * (p + m)..s * (p + m) + s];
            let x2 = &x[s * (p + 2 * m)..s * (p + 2 * m) + s];
            let out = &mut y[s * 3 * p..s * 3 * p + 3 * s];
            let (y0, y12) = out.split_at_mut(s);
            let (y1, y2) = y12.split_at_mut(s);
            for q in 0..s {
                let (a0, a1, a2) = (x0[q], x1[q], x2[q]);
                let sum = a1 + a2;
                let t = a0 - sum * 0.5;
                let d = (a1 - a2) * h;
                let u = C::new(-d.im, d.re); // i·h·(a1 − a2)
                y0[q] = a0 + sum;
                y1[q] = (t + u) * w1;
                y2[q] = (t - u) * w2;
            }
        }
    }

    /// Any radix, by its direct DFT (only for prime factors above 3).
    fn generic(&self, pass: &Pass, roots: &[C], x: &[C], y: &mut [C]) {
        let (r, m, s) = (pass.radix, pass.len / pass.radix, pass.stride);
        let tw = &self.twiddles[pass.twiddle_at..pass.twiddle_at + (r - 1) * m];
        for p in 0..m {
            for q in 0..s {
                for u in 0..r {
                    let mut acc = C::new(0.0, 0.0);
                    for t in 0..r {
                        acc += x[q + s * (p + t * m)] * roots[(t * u) % r];
                    }
                    let w = if u == 0 { C::new(1.0, 0.0) } else { tw[(r - 1) * p + u - 1] };
                    y[q + s * (r * p + u)] = acc * w;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(x: &[C], forward: bool) -> Vec<Complex<f64>> {
        let n = x.len();
        (0..n)
            .map(|k| {
                let mut acc = Complex::new(0.0, 0.0);
                for (j, v) in x.iter().enumerate() {
                    let ph = 2.0 * std::f64::consts::PI * ((k * j) % n) as f64 / n as f64;
                    let w = Complex::new(ph.cos(), if forward { -ph.sin() } else { ph.sin() });
                    acc += Complex::new(v.re as f64, v.im as f64) * w;
                }
                acc
            })
            .collect()
    }

    fn signal(n: usize) -> Vec<C> {
        (0..n)
            .map(|i| {
                C::new(
                    ((i * 7919 % 613) as f32 / 306.0 - 1.0) * 0.9,
                    ((i * 104_729 % 211) as f32 / 105.0 - 1.0) * 0.5,
                )
            })
            .collect()
    }

    /// Every kind of length: 1, powers of two (odd and even exponents), of three, their
    /// products (the pitch tracker's 2^a·3), and lengths with primes 5, 7 and a large prime.
    #[test]
    fn matches_the_naive_dft() {
        for n in [
            1usize, 2, 3, 4, 5, 7, 8, 16, 27, 32, 48, 96, 100, 108, 128, 144, 210, 256, 384, 512, 768, 1000,
            1009, 2048,
        ] {
            for direction in [FftDirection::Forward, FftDirection::Inverse] {
                let fwd = direction == FftDirection::Forward;
                let x = signal(n);
                let mut buf = x.clone();
                let fft = StockhamFft::new(n, direction);
                let mut scratch = vec![C::new(0.0, 0.0); fft.scratch_len()];
                fft.process(&mut buf, &mut scratch);
                let want = naive(&x, fwd);
                let tol = 3e-6 * (n as f64).sqrt() * (n as f64).log2().max(1.0);
                for (k, (got, w)) in buf.iter().zip(&want).enumerate() {
                    let err = ((got.re as f64 - w.re).powi(2) + (got.im as f64 - w.im).powi(2)).sqrt();
                    assert!(err < tol, "n {n} {direction:?} bin {k}: {got} vs {w}");
                }
            }
        }
    }

    /// Agrees with rustfft (the native transform) to float rounding on the analysis' lengths.
    #[test]
    fn matches_rustfft() {
        for n in [256usize, 384, 512, 1024] {
            let x = signal(n);
            let mut ours = x.clone();
            let fft = StockhamFft::new(n, FftDirection::Forward);
            fft.process(&mut ours, &mut vec![C::new(0.0, 0.0); n]);
            let mut theirs = x.clone();
            rustfft::FftPlanner::<f32>::new().plan_fft_forward(n).process(&mut theirs);
            let peak = theirs.iter().map(|z| z.norm()).fold(0.0f32, f32::max);
            for (a, b) in ours.iter().zip(&theirs) {
                assert!((a - b).norm() <= 2e-6 * peak * (n as f32).log2(), "n {n}: {a} vs {b}");
            }
        }
    }

    /// Forward then inverse gives n times the input back.
    #[test]
    fn inverse_undoes_forward() {
        for n in [6usize, 12, 64, 243, 384, 770] {
            let x = signal(n);
            let mut buf = x.clone();
            let mut scratch = vec![C::new(0.0, 0.0); n];
            StockhamFft::new(n, FftDirection::Forward).process(&mut buf, &mut scratch);
            StockhamFft::new(n, FftDirection::Inverse).process(&mut buf, &mut scratch);
            for (b, v) in buf.iter().zip(&x) {
                assert!((b / n as f32 - v).norm() < 2e-5, "n {n}");
            }
        }
    }
}
