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
//!
//! Transforms run four at a time ([`StockhamFft::process_prefix_x4`]): every element is four
//! lanes, one per transform ([`F4`], [`C4`]), so each butterfly is a handful of SIMD
//! operations on whole registers (simd128 in the browser) with no shuffles, and the passes
//! alternate between the buffer and the scratch. The analysis has many short frames to
//! transform; [`StockhamFft::process`] is a batch of one.

use rustfft::num_complex::Complex;
use rustfft::FftDirection;
use std::ops::{Add, Mul, Neg, Sub};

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

    /// Scratch `process` needs, in complex numbers: room for a batch's four lanes, twice.
    pub fn scratch_len(&self) -> usize {
        8 * self.n
    }

    /// Transforms `buf` (length `len()`) in place, unnormalised, using `scratch`
    /// (at least `scratch_len()` long): a batch of one (see [`process_prefix_x4`](Self::process_prefix_x4)).
    pub fn process(&self, buf: &mut [C], scratch: &mut [C]) {
        self.process_prefix(buf, scratch, self.n);
    }

    /// [`process`](Self::process) when only bins `0..n_out` of the result are wanted: those
    /// bins get exactly the values `process` gives them, the rest of `buf` is left unspecified.
    pub fn process_prefix(&self, buf: &mut [C], scratch: &mut [C], n_out: usize) {
        let n = self.n;
        let n_out = n_out.min(n);
        assert!(buf.len() == n && scratch.len() >= 8 * n, "FFT buffer lengths");
        let lanes = as_lanes(&mut scratch[..8 * n]);
        let (re, rest) = lanes.split_at_mut(n);
        let (im, rest) = rest.split_at_mut(n);
        let (scratch_re, scratch_im) = rest.split_at_mut(n);
        for ((r, i), z) in re.iter_mut().zip(im.iter_mut()).zip(buf.iter()) {
            (*r, *i) = (F4([z.re, 0.0, 0.0, 0.0]), F4([z.im, 0.0, 0.0, 0.0]));
        }
        self.process_prefix_x4(re, im, scratch_re, scratch_im, n_out);
        for ((z, r), i) in buf[..n_out].iter_mut().zip(&*re).zip(&*im) {
            *z = C::new(r.0[0], i.0[0]);
        }
    }
}

/// Four floats: the same element of four transforms (see [`StockhamFft::process_prefix_x4`]).
/// Every operation works lane by lane; the compiler maps them onto one SIMD register.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(transparent)]
pub struct F4(pub [f32; 4]);

impl Add for F4 {
    type Output = F4;
    #[inline(always)]
    fn add(self, o: F4) -> F4 {
        F4(std::array::from_fn(|i| self.0[i] + o.0[i]))
    }
}

impl Sub for F4 {
    type Output = F4;
    #[inline(always)]
    fn sub(self, o: F4) -> F4 {
        F4(std::array::from_fn(|i| self.0[i] - o.0[i]))
    }
}

impl Mul<f32> for F4 {
    type Output = F4;
    #[inline(always)]
    fn mul(self, k: f32) -> F4 {
        F4(self.0.map(|v| v * k))
    }
}

impl Mul for F4 {
    type Output = F4;
    #[inline(always)]
    fn mul(self, o: F4) -> F4 {
        F4(std::array::from_fn(|i| self.0[i] * o.0[i]))
    }
}

impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        F4(self.0.map(|v| -v))
    }
}

/// One complex element of four transforms, split into its real and imaginary lanes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct C4 {
    pub re: F4,
    pub im: F4,
}

impl Add for C4 {
    type Output = C4;
    #[inline(always)]
    fn add(self, o: C4) -> C4 {
        C4 { re: self.re + o.re, im: self.im + o.im }
    }
}

impl Sub for C4 {
    type Output = C4;
    #[inline(always)]
    fn sub(self, o: C4) -> C4 {
        C4 { re: self.re - o.re, im: self.im - o.im }
    }
}

impl Mul<f32> for C4 {
    type Output = C4;
    #[inline(always)]
    fn mul(self, k: f32) -> C4 {
        C4 { re: self.re * k, im: self.im * k }
    }
}

impl C4 {
    /// Each lane times `w`, as `Complex`'s product: (re·w.re − im·w.im, re·w.im + im·w.re).
    #[inline(always)]
    pub fn times(self, w: C) -> C4 {
        C4 { re: self.re * w.re - self.im * w.im, im: self.re * w.im + self.im * w.re }
    }
}

/// A batch's real and imaginary lanes, to read ...
type Split4<'a> = (&'a [F4], &'a [F4]);
/// ... and to write.
type Split4Mut<'a> = (&'a mut [F4], &'a mut [F4]);

/// How a pass treats the twiddles of its row p = 0 (all exactly 1): the first pass of radix
/// 4 or 8 multiplies by them anyway, the other kernels skip them. Kept apart so each lane of
/// a batch gets the bits of the single transform.
#[derive(Clone, Copy, PartialEq)]
enum RowZero {
    Multiplied,
    Skipped,
}

impl StockhamFft {
    /// Four transforms of this length at once: element k of transform j is lane j of
    /// `re[k]`, `im[k]`. In place, with `scratch_re`, `scratch_im` (each at least `len()`);
    /// only bins `0..n_out` are then meaningful. Each lane gets exactly the bits
    /// [`process_prefix`](Self::process_prefix) gives that transform alone, but every
    /// butterfly now works on four transforms in one SIMD operation, with no shuffles between
    /// split and interleaved numbers: the pitch tracker transforms its frames four pairs at a time.
    pub fn process_prefix_x4(
        &self,
        re: &mut [F4],
        im: &mut [F4],
        scratch_re: &mut [F4],
        scratch_im: &mut [F4],
        n_out: usize,
    ) {
        let n = self.n;
        let n_out = n_out.min(n);
        assert!(
            re.len() == n && im.len() == n && scratch_re.len() >= n && scratch_im.len() >= n,
            "FFT buffer lengths"
        );
        let (scratch_re, scratch_im) = (&mut scratch_re[..n], &mut scratch_im[..n]);
        // The kernels are the forward transform's; the inverse is conj(FFT(conj(x))).
        let sign = if self.forward { 1.0 } else { -1.0 };
        if !self.forward {
            for v in im.iter_mut() {
                *v = *v * sign;
            }
        }
        let mut in_buf = true;
        let mut roots_at = 0;
        for (k, pass) in self.passes.iter().enumerate() {
            let (x, y): (Split4, Split4Mut) = if in_buf {
                ((&*re, &*im), (&mut *scratch_re, &mut *scratch_im))
            } else {
                ((&*scratch_re, &*scratch_im), (&mut *re, &mut *im))
            };
            let prefix_only = k + 1 == self.passes.len() && pass.len == pass.radix && n_out <= pass.stride;
            let first = pass.stride == 1;
            match pass.radix {
                3 if prefix_only => last_pass_prefix_x4(pass, x, y, n_out, dft3),
                4 if first => self.pass_x4(pass, x, y, dft4, RowZero::Multiplied),
                8 => self.pass_x4(pass, x, y, dft8, RowZero::Multiplied),
                4 => self.pass_x4(pass, x, y, dft4, RowZero::Skipped),
                2 => self.pass_x4(pass, x, y, |[a0, a1]| [a0 + a1, a0 - a1], RowZero::Skipped),
                3 => self.pass_x4(pass, x, y, dft3, RowZero::Skipped),
                r => {
                    self.generic_x4(pass, &self.roots[roots_at..roots_at + r], x, y);
                    roots_at += r;
                }
            }
            in_buf = !in_buf;
        }
        if !in_buf {
            re[..n_out].copy_from_slice(&scratch_re[..n_out]);
            im[..n_out].copy_from_slice(&scratch_im[..n_out]);
        }
        if !self.forward {
            for v in &mut im[..n_out] {
                *v = *v * sign;
            }
        }
    }

    /// A pass of radix `R` on four transforms (see [`pass`](Self::pass): the same indices,
    /// butterflies and twiddle products, each element four lanes wide).
    #[inline(never)]
    fn pass_x4<const R: usize>(
        &self,
        pass: &Pass,
        (xr, xi): Split4,
        (yr, yi): Split4Mut,
        dft: impl Fn([C4; R]) -> [C4; R],
        row_zero: RowZero,
    ) {
        let (m, s) = (pass.len / R, pass.stride);
        let n = pass.len * s;
        // Input q + s·(p + t·m) and output q + s·(R·p + u) are < n for q < s, p < m, t, u < R.
        assert!(R * m == pass.len && xr.len() == n && xi.len() == n && yr.len() == n && yi.len() == n);
        let tw = &self.twiddles[pass.twiddle_at..pass.twiddle_at + (R - 1) * m];
        for p in 0..m {
            let w = &tw[(R - 1) * p..(R - 1) * (p + 1)];
            let skip_row = p == 0 && row_zero == RowZero::Skipped;
            for q in 0..s {
                // SAFETY: in bounds by the assertion above.
                let c = dft(std::array::from_fn(|t| unsafe {
                    let i = q + s * (p + t * m);
                    C4 { re: *xr.get_unchecked(i), im: *xi.get_unchecked(i) }
                }));
                for u in 0..R {
                    let v = if u == 0 || skip_row { c[u] } else { c[u].times(w[u - 1]) };
                    let o = q + s * (R * p + u);
                    // SAFETY: as above.
                    unsafe {
                        *yr.get_unchecked_mut(o) = v.re;
                        *yi.get_unchecked_mut(o) = v.im;
                    }
                }
            }
        }
    }

    /// [`generic`](Self::generic) on four transforms.
    fn generic_x4(&self, pass: &Pass, roots: &[C], (xr, xi): Split4, (yr, yi): Split4Mut) {
        let (r, m, s) = (pass.radix, pass.len / pass.radix, pass.stride);
        let tw = &self.twiddles[pass.twiddle_at..pass.twiddle_at + (r - 1) * m];
        for p in 0..m {
            for q in 0..s {
                for u in 0..r {
                    let mut acc = C4::default();
                    for t in 0..r {
                        let i = q + s * (p + t * m);
                        acc = acc + C4 { re: xr[i], im: xi[i] }.times(roots[(t * u) % r]);
                    }
                    let w = if u == 0 { C::new(1.0, 0.0) } else { tw[(r - 1) * p + u - 1] };
                    let v = acc.times(w);
                    let o = q + s * (r * p + u);
                    (yr[o], yi[o]) = (v.re, v.im);
                }
            }
        }
    }
}

/// Bins `0..n_out` (at most the stride) of a last pass on a single row (`len` = `R`): bin q
/// is the butterfly's output 0 (untwiddled) on inputs `q + stride·t`, as in
/// [`StockhamFft::pass_x4`]; the other outputs are not computed.
#[inline(never)]
fn last_pass_prefix_x4<const R: usize>(
    pass: &Pass,
    (xr, xi): Split4,
    (yr, yi): Split4Mut,
    n_out: usize,
    dft: impl Fn([C4; R]) -> [C4; R],
) {
    let s = pass.stride;
    assert!(pass.len == R && n_out <= s && xr.len() == R * s && xi.len() == R * s);
    for (q, (r, i)) in yr[..n_out].iter_mut().zip(&mut yi[..n_out]).enumerate() {
        // SAFETY: q + s·t < s·R = the length of x, by the assertion above.
        let c = dft(std::array::from_fn(|t| unsafe {
            C4 { re: *xr.get_unchecked(q + s * t), im: *xi.get_unchecked(q + s * t) }
        }));
        (*r, *i) = (c[0].re, c[0].im);
    }
}

/// z·ω_4 = z·(−i), the forward transform's quarter turn.
#[inline(always)]
fn rot_quarter(z: C4) -> C4 {
    C4 { re: z.im, im: -z.re }
}

/// The 4-point forward DFT (the radix-4 butterfly, and each half of radix 8).
#[inline(always)]
fn dft4([a0, a1, a2, a3]: [C4; 4]) -> [C4; 4] {
    let (t0, t1, t2) = (a0 + a2, a0 - a2, a1 + a3);
    let t3 = rot_quarter(a1 - a3);
    [t0 + t2, t1 + t3, t0 - t2, t1 - t3]
}

/// The 8-point DFT as two 4-point ones (even and odd inputs) and the ω_8 rotations.
#[inline(always)]
fn dft8(a: [C4; 8]) -> [C4; 8] {
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let e = dft4([a[0], a[2], a[4], a[6]]);
    let o = dft4([a[1], a[3], a[5], a[7]]);
    let o1 = rot_quarter(o[1]);
    let o1 = C4 { re: (o[1].re + o1.re) * h, im: (o[1].im + o1.im) * h }; // ω_8 · o[1]
    let o2 = rot_quarter(o[2]); // ω_8² · o[2]
    let o3 = rot_quarter(o[3]);
    let o3 = C4 { re: (o3.re - o[3].re) * h, im: (o3.im - o[3].im) * h }; // ω_8³ · o[3]
    [e[0] + o[0], e[1] + o1, e[2] + o2, e[3] + o3, e[0] - o[0], e[1] - o1, e[2] - o2, e[3] - o3]
}

/// The 3-point DFT.
#[inline(always)]
fn dft3([a0, a1, a2]: [C4; 3]) -> [C4; 3] {
    let h = -0.866_025_4_f32; // −sin(2π/3)
    let sum = a1 + a2;
    let t = a0 - sum * 0.5;
    let d = (a1 - a2) * h;
    let u = C4 { re: -d.im, im: d.re }; // i·h·(a1 − a2)
    [a0 + sum, t + u, t - u]
}

/// `n` complex numbers as `n / 2` elements of four lanes (`n` even).
fn as_lanes(z: &mut [C]) -> &mut [F4] {
    // SAFETY: num_complex::Complex<f32> is #[repr(C)] { re: f32, im: f32 } and F4 is
    // #[repr(transparent)] over [f32; 4]: both are plain floats with the alignment of f32, so
    // 2k complex numbers are exactly k elements; the view borrows `z` mutably for its life.
    unsafe { std::slice::from_raw_parts_mut(z.as_mut_ptr().cast::<F4>(), z.len() / 2) }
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
            fft.process(&mut ours, &mut vec![C::new(0.0, 0.0); fft.scratch_len()]);
            let mut theirs = x.clone();
            rustfft::FftPlanner::<f32>::new().plan_fft_forward(n).process(&mut theirs);
            let peak = theirs.iter().map(|z| z.norm()).fold(0.0f32, f32::max);
            for (a, b) in ours.iter().zip(&theirs) {
                assert!((a - b).norm() <= 2e-6 * peak * (n as f32).log2(), "n {n}: {a} vs {b}");
            }
        }
    }

    /// A prefix of the bins is exactly those bins of the whole transform, whether or not the
    /// last pass is cut short.
    #[test]
    fn a_prefix_has_the_whole_transforms_bits() {
        for (n, n_out) in
            [(384usize, 86), (384, 128), (384, 129), (384, 384), (96, 5), (256, 40), (6, 2), (3, 1)]
        {
            for direction in [FftDirection::Forward, FftDirection::Inverse] {
                let fft = StockhamFft::new(n, direction);
                let mut whole = signal(n);
                let mut prefix = whole.clone();
                let mut scratch = vec![C::new(0.0, 0.0); 8 * n];
                fft.process(&mut whole, &mut scratch);
                fft.process_prefix(&mut prefix, &mut scratch, n_out);
                for k in 0..n_out {
                    assert_eq!(
                        (prefix[k].re.to_bits(), prefix[k].im.to_bits()),
                        (whole[k].re.to_bits(), whole[k].im.to_bits()),
                        "n {n} prefix {n_out} {direction:?} bin {k}"
                    );
                }
            }
        }
    }

    /// Each lane of a batch of four has exactly the bits of its transform done alone, for
    /// every kind of pass (radix 8, 4, 3, 2, the cut-short last pass and a prime radix).
    #[test]
    fn a_batch_of_four_has_each_transforms_bits() {
        for (n, n_out) in
            [(384usize, 86), (384, 384), (128, 128), (256, 256), (96, 40), (6, 6), (12, 3), (10, 10), (7, 7)]
        {
            for direction in [FftDirection::Forward, FftDirection::Inverse] {
                let fft = StockhamFft::new(n, direction);
                let lanes: Vec<Vec<C>> = (0..4)
                    .map(|j| {
                        signal(n + 3 * j).into_iter().skip(3 * j).map(|z| z * (1.0 + j as f32)).collect()
                    })
                    .collect();
                let mut re: Vec<F4> = (0..n).map(|k| F4(std::array::from_fn(|j| lanes[j][k].re))).collect();
                let mut im: Vec<F4> = (0..n).map(|k| F4(std::array::from_fn(|j| lanes[j][k].im))).collect();
                let (mut sr, mut si) = (vec![F4::default(); n], vec![F4::default(); n]);
                fft.process_prefix_x4(&mut re, &mut im, &mut sr, &mut si, n_out);
                for (j, lane) in lanes.iter().enumerate() {
                    let mut alone = lane.clone();
                    fft.process_prefix(&mut alone, &mut vec![C::new(0.0, 0.0); fft.scratch_len()], n_out);
                    for k in 0..n_out {
                        assert_eq!(
                            (re[k].0[j].to_bits(), im[k].0[j].to_bits()),
                            (alone[k].re.to_bits(), alone[k].im.to_bits()),
                            "n {n} prefix {n_out} {direction:?} lane {j} bin {k}"
                        );
                    }
                }
            }
        }
    }

    /// Forward then inverse gives n times the input back.
    #[test]
    fn inverse_undoes_forward() {
        for n in [6usize, 12, 64, 243, 384, 770] {
            let x = signal(n);
            let mut buf = x.clone();
            let mut scratch = vec![C::new(0.0, 0.0); 8 * n];
            StockhamFft::new(n, FftDirection::Forward).process(&mut buf, &mut scratch);
            StockhamFft::new(n, FftDirection::Inverse).process(&mut buf, &mut scratch);
            for (b, v) in buf.iter().zip(&x) {
                assert!((b / n as f32 - v).norm() < 2e-5, "n {n}");
            }
        }
    }
}
