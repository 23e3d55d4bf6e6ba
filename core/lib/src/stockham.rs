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
//! The passes work on split complex numbers (see [`StockhamFft::process`]) and alternate
//! between the scratch and the buffer's memory; the result is interleaved back at the end.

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
    /// The first pass's twiddles again, by column and split (the real parts of u = 1 for
    /// every p, their imaginary parts, then u = 2 …): its loop over p loads four of them at
    /// once, where rows of complex numbers would be gathered a float at a time.
    first_twiddles: Vec<f32>,
    /// ω_r^k (k < r) of each pass with a radix above 4, in pass order.
    roots: Vec<C>,
}

/// e^(−2πi·k/n), the forward transform's kernel, rounded from f64.
fn root(k: usize, n: usize) -> C {
    let phase = 2.0 * std::f64::consts::PI * (k % n) as f64 / n as f64;
    C::new(phase.cos() as f32, -phase.sin() as f32)
}

/// What the butterflies compute on: one complex number ([`C`]), or the same element of four
/// transforms at once ([`C4`]). The kernels below are written once over it, so a batch of
/// four performs, lane by lane, exactly the operations of a single transform.
trait Cx: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<f32, Output = Self> {
    type F: Copy
        + Add<Output = Self::F>
        + Sub<Output = Self::F>
        + Mul<f32, Output = Self::F>
        + Neg<Output = Self::F>;
    fn new(re: Self::F, im: Self::F) -> Self;
    fn re(self) -> Self::F;
    fn im(self) -> Self::F;
}

impl Cx for C {
    type F = f32;
    #[inline(always)]
    fn new(re: f32, im: f32) -> C {
        C::new(re, im)
    }
    #[inline(always)]
    fn re(self) -> f32 {
        self.re
    }
    #[inline(always)]
    fn im(self) -> f32 {
        self.im
    }
}

/// z·ω_4 = z·(−i), the forward transform's quarter turn.
#[inline(always)]
fn rot_quarter<Z: Cx>(z: Z) -> Z {
    Z::new(z.im(), -z.re())
}

/// The 4-point forward DFT of `a0..a3` (the radix-4 butterfly, and each half of radix 8).
#[inline(always)]
fn dft4<Z: Cx>(a0: Z, a1: Z, a2: Z, a3: Z) -> [Z; 4] {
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
        let mut first_twiddles = Vec::new();
        if let Some(&Pass { radix, len, twiddle_at, .. }) = passes.first() {
            let row = |p: usize| &twiddles[twiddle_at + (radix - 1) * p..][..radix - 1];
            for u in 1..radix {
                first_twiddles.extend((0..len / radix).map(|p| row(p)[u - 1].re));
                first_twiddles.extend((0..len / radix).map(|p| row(p)[u - 1].im));
            }
        }
        StockhamFft { n, forward, passes, twiddles, first_twiddles, roots }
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
    ///
    /// The passes run on split complex numbers (real parts in one array, imaginary parts in
    /// another): each butterfly row is then plain float arrays that the compiler vectorises
    /// (four lanes of simd128 in the browser), where interleaved `re, im` pairs stay scalar.
    /// The input is split into the scratch, the passes alternate between the scratch and
    /// the buffer's own memory, and the result is interleaved back.
    pub fn process(&self, buf: &mut [C], scratch: &mut [C]) {
        self.process_prefix(buf, scratch, self.n);
    }

    /// [`process`](Self::process) when only bins `0..n_out` of the result are wanted (the
    /// pitch tracker reads 86 lags of a 384-point autocorrelation): those bins get exactly
    /// the values `process` gives them, the rest of `buf` is left unspecified. A last pass of
    /// radix 3 on a single row (each output bin below its stride the sum of three inputs)
    /// computes only the bins wanted, and only those are interleaved back.
    pub fn process_prefix(&self, buf: &mut [C], scratch: &mut [C], n_out: usize) {
        let n = self.n;
        let n_out = n_out.min(n);
        assert!(buf.len() == n && scratch.len() >= n, "FFT buffer lengths");
        // The kernels are the forward transform's; the inverse is conj(FFT(conj(x))).
        let sign = if self.forward { 1.0 } else { -1.0 };
        let a = as_floats(&mut scratch[..n]);
        {
            let (ar, ai) = a.split_at_mut(n);
            for ((r, i), z) in ar.iter_mut().zip(ai.iter_mut()).zip(buf.iter()) {
                (*r, *i) = (z.re, sign * z.im);
            }
        }
        let b = as_floats(buf);
        let mut in_a = true;
        let mut roots_at = 0;
        for (k, pass) in self.passes.iter().enumerate() {
            let (x, y): (&[f32], &mut [f32]) = if in_a { (&*a, &mut *b) } else { (&*b, &mut *a) };
            let (x, y) = (x.split_at(n), y.split_at_mut(n));
            let prefix_only = k + 1 == self.passes.len() && pass.len == pass.radix && n_out <= pass.stride;
            match pass.radix {
                3 if prefix_only => last_pass_prefix(pass, x, y, n_out, dft3),
                4 if pass.stride == 1 => self.first_pass(pass, x, y, |[a0, a1, a2, a3]| dft4(a0, a1, a2, a3)),
                // A radix 8 is only ever the first pass's (see `new`).
                8 => self.first_pass(pass, x, y, dft8),
                // Later 4s come after 4s or an 8 (see `new`): their stride is a multiple of 4.
                4 => self.pass4_by_fours(pass, x, y),
                2 => self.pass(pass, x, y, |[a0, a1]| [a0 + a1, a0 - a1]),
                3 => self.pass(pass, x, y, dft3),
                r => {
                    self.generic(pass, &self.roots[roots_at..roots_at + r], x, y);
                    roots_at += r;
                }
            }
            in_a = !in_a;
        }
        if !in_a {
            // The result is in the buffer's memory, still split.
            a[..n_out].copy_from_slice(&b[..n_out]);
            a[n..n + n_out].copy_from_slice(&b[n..n + n_out]);
        }
        let (ar, ai) = a.split_at(n);
        for ((z, &r), &i) in buf[..n_out].iter_mut().zip(ar).zip(ai) {
            *z = C::new(r, sign * i);
        }
    }

    /// One pass of radix `R` with the butterfly `dft` (ω_R-sums of its `R` inputs), from the
    /// split sequence `x` (real, imaginary) to `y`.
    // Not inlined: as a function's own arguments the four slices are known not to alias,
    // which lets the compiler vectorise the loop over q.
    #[inline(never)]
    fn pass<const R: usize>(
        &self,
        pass: &Pass,
        (xr, xi): (&[f32], &[f32]),
        (yr, yi): (&mut [f32], &mut [f32]),
        dft: impl Fn([C; R]) -> [C; R],
    ) {
        let (m, s) = (pass.len / R, pass.stride);
        let n = pass.len * s;
        // Every index below is < n: input q + s·(p + t·m) and output q + s·(R·p + u), with
        // q < s, p < m, t and u < R, and s·R·m = n. Checked once here instead of per access.
        assert!(R * m == pass.len && xr.len() == n && xi.len() == n && yr.len() == n && yi.len() == n);
        let tw = &self.twiddles[pass.twiddle_at..pass.twiddle_at + (R - 1) * m];
        for p in 0..m {
            let w = &tw[(R - 1) * p..(R - 1) * (p + 1)];
            for q in 0..s {
                // SAFETY: in bounds by the assertion above (see the index ranges there).
                let c = dft(std::array::from_fn(|t| unsafe {
                    let i = q + s * (p + t * m);
                    C::new(*xr.get_unchecked(i), *xi.get_unchecked(i))
                }));
                for u in 0..R {
                    // Row 0's twiddles (and every u = 0) are 1.
                    let v = if u == 0 || p == 0 { c[u] } else { c[u] * w[u - 1] };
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

    /// [`pass`](Self::pass) of radix 4 after the first (its stride a multiple of 4): q goes
    /// four at a time, each operation on four lanes at once (the same operations as `dft4`
    /// and the twiddle products, lane by lane). The compiler vectorised `pass`'s loop over q
    /// only from 16 iterations on, and left it scalar wherever a row had twiddles: the
    /// second passes of 128, 256 and 384 points (stride 4 or 8) ran a float at a time.
    #[inline(never)]
    fn pass4_by_fours(&self, pass: &Pass, (xr, xi): (&[f32], &[f32]), (yr, yi): (&mut [f32], &mut [f32])) {
        type V = [f32; 4];
        let add = |a: V, b: V| -> V { std::array::from_fn(|i| a[i] + b[i]) };
        let sub = |a: V, b: V| -> V { std::array::from_fn(|i| a[i] - b[i]) };
        let (m, s) = (pass.len / 4, pass.stride);
        let n = pass.len * s;
        assert!(
            4 * m == pass.len && s.is_multiple_of(4) && [xr.len(), xi.len(), yr.len(), yi.len()] == [n; 4]
        );
        let tw = &self.twiddles[pass.twiddle_at..pass.twiddle_at + 3 * m];
        // Every four lanes read, q + s·(p + t·m) + 0..4, and written, q + s·(4p + u) + 0..4,
        // lie below s·4m = n for q ≤ s − 4, p < m and t, u < 4: checked once, by the assertion.
        // SAFETY: `i + 4 ≤ x.len()` (above); [f32; 4] has the alignment of f32.
        let load = |x: &[f32], i: usize| -> V { unsafe { x.as_ptr().add(i).cast::<V>().read() } };
        for p in 0..m {
            for q in (0..s).step_by(4) {
                let at = |t: usize| q + s * (p + t * m);
                let (ar, ai): ([V; 4], [V; 4]) =
                    (std::array::from_fn(|t| load(xr, at(t))), std::array::from_fn(|t| load(xi, at(t))));
                // dft4: t0 = a0 + a2, t1 = a0 − a2, t2 = a1 + a3, t3 = −i·(a1 − a3).
                let (t0r, t0i, t1r, t1i) =
                    (add(ar[0], ar[2]), add(ai[0], ai[2]), sub(ar[0], ar[2]), sub(ai[0], ai[2]));
                let (t2r, t2i) = (add(ar[1], ar[3]), add(ai[1], ai[3]));
                let (dr, di) = (sub(ar[1], ar[3]), sub(ai[1], ai[3]));
                let (t3r, t3i): (V, V) = (di, std::array::from_fn(|i| -dr[i]));
                let c = [
                    (add(t0r, t2r), add(t0i, t2i)),
                    (add(t1r, t3r), add(t1i, t3i)),
                    (sub(t0r, t2r), sub(t0i, t2i)),
                    (sub(t1r, t3r), sub(t1i, t3i)),
                ];
                for (u, (cr, ci)) in c.into_iter().enumerate() {
                    let (vr, vi): (V, V) = if u == 0 || p == 0 {
                        (cr, ci)
                    } else {
                        // The product of Complex: (c.re·w.re − c.im·w.im, c.re·w.im + c.im·w.re).
                        let w = tw[3 * p + u - 1];
                        (
                            std::array::from_fn(|i| cr[i] * w.re - ci[i] * w.im),
                            std::array::from_fn(|i| cr[i] * w.im + ci[i] * w.re),
                        )
                    };
                    let o = q + s * (4 * p + u);
                    // SAFETY: o + 4 ≤ n (see `load`).
                    unsafe {
                        yr.as_mut_ptr().add(o).cast::<V>().write(vr);
                        yi.as_mut_ptr().add(o).cast::<V>().write(vi);
                    }
                }
            }
        }
    }

    /// [`pass`](Self::pass) for the first pass (stride 1), whose loop over `q` has a single
    /// iteration: here the loop over `p` is the inner one, so that it vectorises (its loads
    /// are `R` runs of consecutive inputs, as are its twiddles (by column, see
    /// `first_twiddles`); its stores are interleaved by `R`).
    #[inline(never)]
    fn first_pass<const R: usize>(
        &self,
        pass: &Pass,
        (xr, xi): (&[f32], &[f32]),
        (yr, yi): (&mut [f32], &mut [f32]),
        dft: impl Fn([C; R]) -> [C; R],
    ) {
        let m = pass.len / R;
        let n = pass.len;
        // Input p + t·m and output R·p + u are < n for p < m, t and u < R.
        assert!(pass.stride == 1 && R * m == n && [xr.len(), xi.len(), yr.len(), yi.len()] == [n; 4]);
        // Real parts of column u at 2(u − 1)·m + p, imaginary parts m further on.
        let tw = &self.first_twiddles[..2 * (R - 1) * m];
        for p in 0..m {
            // SAFETY: in bounds by the assertion above.
            let c = dft(std::array::from_fn(|t| unsafe {
                C::new(*xr.get_unchecked(p + t * m), *xi.get_unchecked(p + t * m))
            }));
            for u in 0..R {
                // Row 0's twiddles are exactly 1: multiplying by them changes no value.
                // SAFETY: 2(u − 1)·m + m + p < 2(R − 1)·m for u < R and p < m.
                let w = |u: usize| unsafe {
                    C::new(*tw.get_unchecked(2 * (u - 1) * m + p), *tw.get_unchecked((2 * u - 1) * m + p))
                };
                let v = if u == 0 { c[0] } else { c[u] * w(u) };
                // SAFETY: as above.
                unsafe {
                    *yr.get_unchecked_mut(R * p + u) = v.re;
                    *yi.get_unchecked_mut(R * p + u) = v.im;
                }
            }
        }
    }

    /// A pass of any radix: direct O(r²) butterflies with the table `roots` (ω_r^k).
    fn generic(
        &self,
        pass: &Pass,
        roots: &[C],
        (xr, xi): (&[f32], &[f32]),
        (yr, yi): (&mut [f32], &mut [f32]),
    ) {
        let (r, m, s) = (pass.radix, pass.len / pass.radix, pass.stride);
        let tw = &self.twiddles[pass.twiddle_at..pass.twiddle_at + (r - 1) * m];
        for p in 0..m {
            for q in 0..s {
                for u in 0..r {
                    let mut acc = C::new(0.0, 0.0);
                    for t in 0..r {
                        let i = q + s * (p + t * m);
                        acc += C::new(xr[i], xi[i]) * roots[(t * u) % r];
                    }
                    let w = if u == 0 { C::new(1.0, 0.0) } else { tw[(r - 1) * p + u - 1] };
                    let v = acc * w;
                    let o = q + s * (r * p + u);
                    (yr[o], yi[o]) = (v.re, v.im);
                }
            }
        }
    }
}

/// Four floats: the same element of four transforms (see [`StockhamFft::process_prefix_x4`]).
/// Every operation works lane by lane; the compiler maps them onto one SIMD register.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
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

impl Cx for C4 {
    type F = F4;
    #[inline(always)]
    fn new(re: F4, im: F4) -> C4 {
        C4 { re, im }
    }
    #[inline(always)]
    fn re(self) -> F4 {
        self.re
    }
    #[inline(always)]
    fn im(self) -> F4 {
        self.im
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
        // As in `process_prefix`: the inverse is conj(FFT(conj(x))).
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
                4 if first => {
                    self.pass_x4(pass, x, y, |[a0, a1, a2, a3]| dft4(a0, a1, a2, a3), RowZero::Multiplied)
                }
                8 => self.pass_x4(pass, x, y, dft8, RowZero::Multiplied),
                4 => self.pass_x4(pass, x, y, |[a0, a1, a2, a3]| dft4(a0, a1, a2, a3), RowZero::Skipped),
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

/// [`last_pass_prefix`] on four transforms.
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

/// Bins `0..n_out` (at most the stride) of a last pass on a single row (`len` = `R`): bin q
/// is the butterfly's output 0 (untwiddled) on inputs `q + stride·t`, as in
/// [`StockhamFft::pass`]; the other outputs are not computed.
#[inline(never)]
fn last_pass_prefix<const R: usize>(
    pass: &Pass,
    (xr, xi): (&[f32], &[f32]),
    (yr, yi): (&mut [f32], &mut [f32]),
    n_out: usize,
    dft: impl Fn([C; R]) -> [C; R],
) {
    let s = pass.stride;
    assert!(pass.len == R && n_out <= s && xr.len() == R * s && xi.len() == R * s);
    for (q, (r, i)) in yr[..n_out].iter_mut().zip(&mut yi[..n_out]).enumerate() {
        // SAFETY: q + s·t < s·R = the length of x, by the assertion above.
        let c = dft(std::array::from_fn(|t| unsafe {
            C::new(*xr.get_unchecked(q + s * t), *xi.get_unchecked(q + s * t))
        }));
        (*r, *i) = (c[0].re, c[0].im);
    }
}

/// `n` complex numbers as their `2n` floats.
fn as_floats(z: &mut [C]) -> &mut [f32] {
    // SAFETY: num_complex::Complex<f32> is #[repr(C)] { re: f32, im: f32 }: two floats, no
    // padding, the alignment of f32; the view borrows `z` mutably for its whole life.
    unsafe { std::slice::from_raw_parts_mut(z.as_mut_ptr().cast::<f32>(), 2 * z.len()) }
}

/// The 8-point DFT as two 4-point ones (even and odd inputs) and the ω_8 rotations.
#[inline(always)]
fn dft8<Z: Cx>(a: [Z; 8]) -> [Z; 8] {
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let e = dft4(a[0], a[2], a[4], a[6]);
    let o = dft4(a[1], a[3], a[5], a[7]);
    let o1 = rot_quarter(o[1]);
    let o1 = Z::new((o[1].re() + o1.re()) * h, (o[1].im() + o1.im()) * h); // ω_8 · o[1]
    let o2 = rot_quarter(o[2]); // ω_8² · o[2]
    let o3 = rot_quarter(o[3]);
    let o3 = Z::new((o3.re() - o[3].re()) * h, (o3.im() - o[3].im()) * h); // ω_8³ · o[3]
    [e[0] + o[0], e[1] + o1, e[2] + o2, e[3] + o3, e[0] - o[0], e[1] - o1, e[2] - o2, e[3] - o3]
}

/// The 3-point DFT.
#[inline(always)]
fn dft3<Z: Cx>([a0, a1, a2]: [Z; 3]) -> [Z; 3] {
    let h = -0.866_025_4_f32; // −sin(2π/3)
    let sum = a1 + a2;
    let t = a0 - sum * 0.5;
    let d = (a1 - a2) * h;
    let u = Z::new(-d.im(), d.re()); // i·h·(a1 − a2)
    [a0 + sum, t + u, t - u]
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
                let mut scratch = vec![C::new(0.0, 0.0); n];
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
                    fft.process_prefix(&mut alone, &mut vec![C::new(0.0, 0.0); n], n_out);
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
            let mut scratch = vec![C::new(0.0, 0.0); n];
            StockhamFft::new(n, FftDirection::Forward).process(&mut buf, &mut scratch);
            StockhamFft::new(n, FftDirection::Inverse).process(&mut buf, &mut scratch);
            for (b, v) in buf.iter().zip(&x) {
                assert!((b / n as f32 - v).norm() < 2e-5, "n {n}");
            }
        }
    }
}
