//! Fast decimal formatting for the text exports: integer arithmetic, digits written at
//! fixed places straight into the output buffer ([`Text`]), so writing a 10-minute
//! timeline stays within a few milliseconds. The writers assemble ASCII bytes and turn
//! them into a `String` once at the end.

use std::mem::MaybeUninit;

/// Text assembled by the export writers: the first `len` bytes of an allocation that
/// is written in place and never zeroed (zeroing the room of every number was a tenth
/// of the JSON export).
///
/// Numbers are written without a vector's length bookkeeping: each gets a fixed 32
/// bytes of room (one comparison against the allocation, which only grows when the
/// estimate falls short; the slice of the room then needs no second check), its digits
/// go straight into place and `len` moves on by the text's length. Inlined into a
/// writer's loop, `len` stays in a register, so one number does not wait for the
/// previous one's length to be stored and read back.
///
/// Invariant: every byte below `len` has been written, and `len <= buf.len()`.
pub(crate) struct Text {
    buf: Box<[MaybeUninit<u8>]>,
    len: usize,
}

/// Room every number gets: a sign, 19 digits, a point and decimals fit in 21 bytes.
const NUMBER_ROOM: usize = 32;

impl Text {
    /// Empty text; `capacity` bytes are allocated at once (an estimate of the length).
    pub(crate) fn with_capacity(capacity: usize) -> Self {
        Text { buf: Box::new_uninit_slice(capacity), len: 0 }
    }

    /// `n` writable bytes right after the text.
    #[inline(always)]
    fn room(&mut self, n: usize) -> &mut [MaybeUninit<u8>] {
        if self.buf.len() - self.len < n {
            self.grow(n);
        }
        &mut self.buf[self.len..self.len + n]
    }

    /// At least `n` more bytes of room (doubling, so growth stays amortised).
    #[cold]
    #[inline(never)]
    fn grow(&mut self, n: usize) {
        let mut bigger = Box::new_uninit_slice(self.len + n.max(self.buf.len()));
        bigger[..self.len].copy_from_slice(&self.buf[..self.len]);
        self.buf = bigger;
    }

    #[inline(always)]
    pub(crate) fn bytes(&mut self, b: &[u8]) {
        self.room(b.len()).write_copy_of_slice(b);
        self.len += b.len();
    }

    #[inline(always)]
    pub(crate) fn push(&mut self, b: u8) {
        self.room(1)[0].write(b);
        self.len += 1;
    }

    #[inline(always)]
    pub(crate) fn push_str(&mut self, s: &str) {
        self.bytes(s.as_bytes());
    }

    /// Append `x` rounded to `D` decimals, always with exactly that many (`0.50`, `12.00`).
    /// Negative zero prints as zero; non-finite values print as 0 (the exports never hold
    /// them; this keeps the output parseable regardless).
    #[inline(always)]
    pub(crate) fn fixed<const D: usize>(&mut self, x: f64) {
        self.decimal::<D>(b"", x, false);
    }

    /// Append `x` rounded to at most `D` decimals, without trailing zeros (`0.5`, `12`,
    /// `0.0333`): the shortest text that reads back to the rounded value.
    #[inline(always)]
    pub(crate) fn trimmed<const D: usize>(&mut self, x: f64) {
        self.decimal::<D>(b"", x, true);
    }

    /// Append the bytes `key` (a JSON key with its punctuation), then `x` as
    /// [`Text::trimmed`] writes it, with one check of the room for both: the JSON records
    /// are mostly such pairs.
    #[inline(always)]
    pub(crate) fn field<const D: usize>(&mut self, key: &[u8], x: f64) {
        self.decimal::<D>(key, x, true);
    }

    /// Append a non-negative integer.
    pub(crate) fn u64(&mut self, v: u64) {
        let n = digits(v);
        write_integer(self.room(n), n, v);
        self.len += n;
    }

    /// `prefix`, then `x` to `D` decimals. `D` is a constant, so the divisions by powers
    /// of ten compile to multiplications.
    #[inline(always)]
    fn decimal<const D: usize>(&mut self, prefix: &[u8], x: f64, trim: bool) {
        const { assert!(D <= 9, "at most nine decimals") };
        // Round half away from zero. `as u64` truncates, so adding 0.5 to the magnitude
        // rounds without a call into libm.
        let magnitude = x.abs() * POW10[D] as f64 + 0.5;
        // One test for huge values and for infinities and NaN (which fail every comparison).
        let ordinary = magnitude < 4.0e18;
        if !ordinary {
            self.bytes(prefix);
            return self.large::<D>(x, trim);
        }
        debug_assert!((0.5..4.0e18).contains(&magnitude));
        // SAFETY: `magnitude` is finite and in [0.5, 4e18) (tested just above), within i64.
        // The saturating `as` conversion cost four more instructions per number (5 % of
        // the JSON export).
        let scaled = unsafe { magnitude.to_int_unchecked::<i64>() } as u64;
        let int = scaled / POW10[D];
        // Below 10^9, so 32-bit arithmetic suffices for the fraction.
        let frac = (scaled % POW10[D]) as u32;
        // Trailing zeros of the fraction without a loop: it ends in k zeros exactly when
        // 10^k divides it, so the count is the number of k in 1..=D that do (D for 0);
        // divisibility by a constant is a multiply and a compare. Nine in ten measured
        // values end in a nonzero digit, which one test answers; inlined, each field has
        // its own branch, so a field that always ends in zeros is predicted as well.
        let places = if !trim || !frac.is_multiple_of(10) {
            D
        } else {
            D - (1..=D).filter(|&k| frac.is_multiple_of(POW10[k] as u32)).count()
        };
        // Sign, integer, point and all D decimals at fixed places, then `len` moves on by
        // the text's length (dropping the trimmed zeros, and the point when no decimal is
        // left): no loop over digits whose trip count varies, no copy.
        let negative = scaled != 0 && x < 0.0;
        let int_end = usize::from(negative) + digits(int);
        let len = int_end + if places > 0 { places + 1 } else { 0 };
        let room = self.room(prefix.len() + NUMBER_ROOM);
        room[..prefix.len()].write_copy_of_slice(prefix);
        let buf = &mut room[prefix.len()..];
        // Every byte the text's length covers is written: the sign place (a digit
        // overwrites it when there is no sign), the integer, the point, all D decimals.
        buf[0].write(b'-');
        write_integer(buf, int_end, int);
        buf[int_end].write(b'.');
        let decimals = &mut buf[int_end + 1..int_end + 1 + D];
        let mut f = frac;
        let mut i = D;
        while i >= 2 {
            // Unrolled: D is a constant.
            let d = (f % 100) as usize * 2;
            f /= 100;
            i -= 2;
            decimals[i..i + 2].write_copy_of_slice(&PAIRS[d..d + 2]);
        }
        if i == 1 {
            decimals[0].write(b'0' + f as u8);
        }
        self.len += prefix.len() + len;
    }

    /// Magnitudes far outside anything an export holds, correct rather than fast; and
    /// non-finite values, which print as 0.
    #[cold]
    #[inline(never)]
    fn large<const D: usize>(&mut self, x: f64, trim: bool) {
        if x.is_finite() {
            self.push_str(&format!("{:.*}", D, x));
        } else {
            self.decimal::<D>(b"", 0.0, trim);
        }
    }

    /// The assembled output as text. Every writer pushes ASCII or whole UTF-8 strings
    /// (the only ways in are [`Text::push_str`], byte-string literals and the digit
    /// writers here), so the bytes are valid UTF-8 by construction. Checking 8 MB again
    /// cost a tenth of the JSON export; debug builds (and so the tests) still check.
    pub(crate) fn into_string(self) -> String {
        let mut whole = std::mem::ManuallyDrop::new(self.buf.into_vec());
        // SAFETY: the pointer and capacity are those of a live vector that is not dropped;
        // `MaybeUninit<u8>` has the layout of `u8`; every byte below `len` has been
        // written and `len` is within the allocation (the type's invariant).
        let buf = unsafe { Vec::from_raw_parts(whole.as_mut_ptr().cast::<u8>(), self.len, whole.capacity()) };
        debug_assert!(std::str::from_utf8(&buf).is_ok(), "exports assemble valid UTF-8");
        // SAFETY: see above — every byte comes from a `&str` or is ASCII.
        unsafe { String::from_utf8_unchecked(buf) }
    }
}

const POW10: [u64; 10] =
    [1, 10, 100, 1_000, 10_000, 100_000, 1_000_000, 10_000_000, 100_000_000, 1_000_000_000];

/// "00" to "99", for writing two digits per division.
const PAIRS: &[u8; 200] = b"0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

/// Decimal digits of `v` (at least one). Export values are mostly below 1000, so those
/// are answered first.
fn digits(v: u64) -> usize {
    match v {
        0..10 => 1,
        10..100 => 2,
        100..1000 => 3,
        _ => 1 + POW10_U64.iter().take_while(|&&p| v >= p).count(),
    }
}

/// 10^1 … 10^19.
const POW10_U64: [u64; 19] = {
    let mut t = [0u64; 19];
    let mut i = 0;
    let mut p = 10u64;
    while i < 19 {
        t[i] = p;
        i += 1;
        if i < 19 {
            p *= 10;
        }
    }
    t
};

/// Write `v` ending just before `buf[end]`; returns where it starts.
fn write_integer(buf: &mut [MaybeUninit<u8>], mut end: usize, mut v: u64) -> usize {
    while v >= 100 {
        let d = (v % 100) as usize * 2;
        v /= 100;
        end -= 2;
        buf[end..end + 2].write_copy_of_slice(&PAIRS[d..d + 2]);
    }
    if v >= 10 {
        let d = v as usize * 2;
        end -= 2;
        buf[end..end + 2].write_copy_of_slice(&PAIRS[d..d + 2]);
    } else {
        end -= 1;
        buf[end].write(b'0' + v as u8);
    }
    end
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixed(x: f64, d: u32) -> String {
        let mut s = Text::with_capacity(0);
        match d {
            0 => s.fixed::<0>(x),
            1 => s.fixed::<1>(x),
            2 => s.fixed::<2>(x),
            3 => s.fixed::<3>(x),
            4 => s.fixed::<4>(x),
            5 => s.fixed::<5>(x),
            6 => s.fixed::<6>(x),
            7 => s.fixed::<7>(x),
            8 => s.fixed::<8>(x),
            9 => s.fixed::<9>(x),
            _ => unreachable!("test decimals"),
        }
        s.into_string()
    }

    fn trimmed(x: f64, d: u32) -> String {
        let mut s = Text::with_capacity(0);
        match d {
            0 => s.trimmed::<0>(x),
            1 => s.trimmed::<1>(x),
            2 => s.trimmed::<2>(x),
            3 => s.trimmed::<3>(x),
            4 => s.trimmed::<4>(x),
            5 => s.trimmed::<5>(x),
            6 => s.trimmed::<6>(x),
            7 => s.trimmed::<7>(x),
            8 => s.trimmed::<8>(x),
            9 => s.trimmed::<9>(x),
            _ => unreachable!("test decimals"),
        }
        s.into_string()
    }

    #[test]
    fn matches_std_formatting() {
        // Against the standard library as the naive reference, over awkward values.
        let values =
            [0.0, -0.0, 0.005, 0.015, 1.0 / 3.0, -2.0 / 3.0, 12.5, 99.99996, 1234.56789, -0.00004, 3.6, 7e12];
        for x in values {
            for d in [0, 2, 4, 6, 8] {
                let p = 10f64.powi(d as i32);
                let want = format!("{:.*}", d as usize, (x * p).round() / p);
                let want = if want.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
                    want.trim_start_matches('-').to_string()
                } else {
                    want
                };
                assert_eq!(fixed(x, d), want, "{x} to {d} places");
                assert_eq!(fixed(x, d).parse::<f64>().unwrap(), trimmed(x, d).parse::<f64>().unwrap());
            }
        }
    }

    /// `fixed` text without its trailing zeros (and point), "-0" as "0": what trimming means.
    fn trim_reference(fixed: &str) -> String {
        let t = if fixed.contains('.') { fixed.trim_end_matches('0').trim_end_matches('.') } else { fixed };
        if t == "-0" {
            "0".into()
        } else {
            t.into()
        }
    }

    #[test]
    fn every_place_count_matches_std_over_many_values() {
        // Random magnitudes from 1e-10 to 1e7, both signs, and values that end in zeros
        // at every place (k / 10^j), for 0 to 9 decimals.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..20_000 {
            let r = next();
            let unit = (r >> 11) as f64 / (1u64 << 53) as f64;
            let sign = if r & 1 == 0 { 1.0 } else { -1.0 };
            let x = match r % 3 {
                0 => sign * 10f64.powf(17.0 * unit - 10.0),
                1 => sign * (next() % 100_000) as f64 / 10f64.powi((next() % 10) as i32),
                _ => sign * unit * 1000.0,
            };
            for d in 0..=9u32 {
                // The documented rounding (half away from zero, at 10^d), then the digits
                // by the standard library's integer formatting.
                let p = 10u64.pow(d);
                let scaled = (x.abs() * p as f64 + 0.5).trunc() as u64;
                let (int, frac) = (scaled / p, scaled % p);
                let digits =
                    if d == 0 { format!("{int}") } else { format!("{int}.{frac:0w$}", w = d as usize) };
                let want = if scaled == 0 || x >= 0.0 { digits } else { format!("-{digits}") };
                let got = fixed(x, d);
                assert_eq!(got, want, "{x:e} to {d} places");
                assert_eq!(trimmed(x, d), trim_reference(&got), "{x:e} to at most {d} places");
            }
        }
    }

    #[test]
    fn fields_are_key_and_trimmed_number() {
        let mut t = Text::with_capacity(0);
        for x in [0.25, -3.0, 1e300, f64::NAN, 12.345_678_9] {
            t.field::<4>(b",\"k\":", x);
        }
        let mut want = String::new();
        for x in ["0.25", "-3", &format!("{:.4}", 1e300), "0", "12.3457"] {
            want.push_str(&format!(",\"k\":{x}"));
        }
        assert_eq!(t.into_string(), want);
    }

    #[test]
    fn trims_trailing_zeros() {
        assert_eq!(trimmed(0.5, 4), "0.5");
        assert_eq!(trimmed(12.0, 4), "12");
        assert_eq!(trimmed(1.0 / 30.0, 6), "0.033333");
        assert_eq!(trimmed(-0.00001, 4), "0");
        assert_eq!(fixed(f64::NAN, 2), "0.00");
        assert_eq!(fixed(f64::NEG_INFINITY, 3), "0.000");
        assert_eq!(trimmed(f64::INFINITY, 4), "0");
        assert_eq!(fixed(-1.0, 2), "-1.00");
        assert_eq!(fixed(1e300, 2).len(), 304);
        for v in [0u64, 7, 10, 99, 100, 12345, u64::MAX] {
            let mut b = Text::with_capacity(0);
            b.u64(v);
            assert_eq!(b.into_string(), v.to_string());
        }
    }
}
