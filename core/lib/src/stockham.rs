//! A small mixed-radix FFT (Stockham autosort), the transform of the WASM build.
//!
//! The browser module is sized by what it links: rustfft's algorithms reach its kernels
//! through `dyn Fft`, which links all three process methods of every butterfly a plan
//! could pick — about 40 KiB of the gzipped module. The analysis asks for a handful of
//! lengths 2^a·3^b (powers of two for the pulse and frame spectra, 2^a·3 for the pitch
//! autocorrelation), which this file transforms with radix-8, -4, -2 and -3 passes (one 8
//! when the power of two is odd, so 384 = 8·4·4·3 takes four passes); any other prime
//! factor gets a direct O(p²) butterfly, so every length ≥ 1 works. The kernels are the
//! forward transform's; the inverse conjugates on the way in and out.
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

/// e^(−2πi·k/n), the forward transform's kernel, rounded from f64.
fn root(k: usize, n: usize) -> C {
    let phase = 2.0 * std::f64::consts::PI * (k % n) as f64 / n as f64;
    C::new(phase.cos() as f32, -phase.sin() as f32)
}

/// z·ω_4 = z·(−i), the forward transform's quarter turn.
#[inline(always)]
fn rot_quarter(z: C) -> C {
    C::new(z.im, -z.re)
}

/// The 4-point forward DFT of `a0..a3` (the radix-4 butterfly, and each half of radix 8).
#[inline(always)]
fn dft4(a0: C, a1: C, a2: C, a3: C) -> [C; 4] {
    let (t0, t1, t2) = (a0 + a2, a0 - a2, a1 + a3);
    let t3 = rot_quarter(a1 - a3);
    [t0 + t2, t1 + t3, t0 - t2, t1 - t3]
}

impl StockhamFft {
    /// The transform of length `n` (0 is treated as 1).
    pub fn new(n: usize, direction: FftDirection) -> StockhamFft {
        let n = n.max(1);
        let forward = direction == FftDirection::Forward;
        // Radices: one 8 when the power of two is odd (else 2·4 would cost a pass more), 4s,
        // then 3s and any other primes.
        let mut radices = Vec::new();
        let mut rest = n;
        let twos = n.trailing_zeros();
        if twos % 2 == 1 {
            radices.push(if twos >= 3 { 8 } else { 2 });
            rest >>= twos.min(3);
        }
        while rest.is_multiple_of(4) {
            radices.push(4);
            rest /= 4;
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
                    twiddles.push(root(p * u, len));
                }
            }
            passes.push(Pass { radix, len, stride, twiddle_at });
            len = m;
            stride *= radix;
        }
        for pass in &passes {
            if !matches!(pass.radix, 2 | 3 | 4 | 8) {
                roots.extend((0..pass.radix).map(|k| root(k, pass.radix)));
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
        // The kernels are the forward transform's; the inverse is conj(FFT(conj(x))).
        if !self.forward {
            buf.iter_mut().for_each(|z| z.im = -z.im);
        }
        let mut in_buf = true;
        let mut roots_at = 0;
        for pass in &self.passes {
            let (x, y): (&[C], &mut [C]) =
                if in_buf { (&*buf, &mut *scratch) } else { (&*scratch, &mut *buf) };
            match pass.radix {
                4 => self.radix4(pass, x, y),
                8 => self.radix8(pass, x, y),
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
        if !self.forward {
            buf.iter_mut().for_each(|z| z.im = -z.im);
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

    /// Radix 4 (ω_4 = −i). Row p = 0 has unit twiddles.
    fn radix4(&self, pass: &Pass, x: &[C], y: &mut [C]) {
        let (m, s) = (pass.len / 4, pass.stride);
        let tw = &self.twiddles[pass.twiddle_at..pass.twiddle_at + 3 * m];
        for p in 0..m {
            let x0 = &x[s * p..s * p + s];
            let x1 = &x[s * (p + m)..s * (p + m) + s];
            let x2 = &x[s * (p + 2 * m)..s * (p + 2 * m) + s];
            let x3 = &x[s * (p + 3 * m)..s * (p + 3 * m) + s];
            let out = &mut y[s * 4 * p..s * 4 * p + 4 * s];
            let (y01, y23) = out.split_at_mut(2 * s);
            let (y0, y1) = y01.split_at_mut(s);
            let (y2, y3) = y23.split_at_mut(s);
            let butterfly = |q: usize| dft4(x0[q], x1[q], x2[q], x3[q]);
            if p == 0 {
                for q in 0..s {
                    [y0[q], y1[q], y2[q], y3[q]] = butterfly(q);
                }
            } else {
                let (w1, w2, w3) = (tw[3 * p], tw[3 * p + 1], tw[3 * p + 2]);
                for q in 0..s {
                    let [c0, c1, c2, c3] = butterfly(q);
                    y0[q] = c0;
                    y1[q] = c1 * w1;
                    y2[q] = c2 * w2;
                    y3[q] = c3 * w3;
                }
            }
        }
    }

    /// Radix 8: two radix-4 butterflies (even and odd inputs) joined by ω_8^u.
    fn radix8(&self, pass: &Pass, x: &[C], y: &mut [C]) {
        let (m, s) = (pass.len / 8, pass.stride);
        let tw = &self.twiddles[pass.twiddle_at..pass.twiddle_at + 7 * m];
        let h = std::f32::consts::FRAC_1_SQRT_2;
        for p in 0..m {
            let input = |t: usize| &x[s * (p + t * m)..s * (p + t * m) + s];
            let xs = [input(0), input(1), input(2), input(3), input(4), input(5), input(6), input(7)];
            let out = &mut y[s * 8 * p..s * 8 * p + 8 * s];
            for q in 0..s {
                let a = |t: usize| xs[t][q];
                let e = dft4(a(0), a(2), a(4), a(6));
                let o = dft4(a(1), a(3), a(5), a(7));
                // ω_8^u·o_u for u = 1, 2, 3 (ω_8 = (1 − i)/√2).
                let o1 = rot_quarter(o[1]);
                let o1 = C::new((o[1].re + o1.re) * h, (o[1].im + o1.im) * h);
                let o2 = rot_quarter(o[2]);
                let o3 = rot_quarter(o[3]);
                let o3 = C::new((o3.re - o[3].re) * h, (o3.im - o[3].im) * h);
                let c = [
                    e[0] + o[0],
                    e[1] + o1,
                    e[2] + o2,
                    e[3] + o3,
                    e[0] - o[0],
                    e[1] - o1,
                    e[2] - o2,
                    e[3] - o3,
                ];
                out[q] = c[0];
                if p == 0 {
                    for u in 1..8 {
                        out[q + s * u] = c[u];
                    }
                } else {
                    for u in 1..8 {
                        out[q + s * u] = c[u] * tw[7 * p + u - 1];
                    }
                }
            }
        }
    }

    fn radix3(&self, pass: &Pass, x: &[C], y: &mut [C]) {
        let (m, s) = (pass.len / 3, pass.stride);
        let tw = &self.twiddles[pass.twiddle_at..pass.twiddle_at + 2 * m];
        // ω_3 = −1/2 − i·√3/2.
        let h = -0.866_025_4_f32;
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
