//! Fast decimal formatting for the text exports: integer arithmetic into a stack buffer,
//! appended to a byte buffer in one copy, so writing a 10-minute timeline stays within
//! a few milliseconds. The writers assemble ASCII bytes and turn them into a `String`
//! once at the end.

/// Append `x` rounded to `decimals` places, always with exactly that many decimals
/// (`0.50`, `12.00`). Negative zero prints as zero; non-finite values print as 0 (the
/// exports never hold them; this keeps the output parseable regardless).
/// `D` is a constant so the divisions by 10^D compile to multiplications.
pub(crate) fn push_fixed<const D: usize>(out: &mut Vec<u8>, x: f64) {
    push_decimal::<D>(out, x, false);
}

/// Append `x` rounded to at most `decimals` places, without trailing zeros (`0.5`,
/// `12`, `0.0333`): the shortest text that reads back to the rounded value.
pub(crate) fn push_trimmed<const D: usize>(out: &mut Vec<u8>, x: f64) {
    push_decimal::<D>(out, x, true);
}

const POW10: [u64; 10] =
    [1, 10, 100, 1_000, 10_000, 100_000, 1_000_000, 10_000_000, 100_000_000, 1_000_000_000];

/// "00" to "99", for writing two digits per division.
const PAIRS: &[u8; 200] = b"0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

fn push_decimal<const D: usize>(out: &mut Vec<u8>, x: f64, trim: bool) {
    const { assert!(D <= 9, "at most nine decimals") };
    let decimals = D;
    let x = if x.is_finite() { x } else { 0.0 };
    // Round half away from zero. `as u64` truncates, so adding 0.5 to the magnitude
    // rounds without a call into libm.
    let magnitude = x.abs() * POW10[decimals] as f64 + 0.5;
    if magnitude >= 4.0e18 {
        // Far outside anything an export holds; keep it correct rather than fast.
        out.extend_from_slice(format!("{:.*}", decimals, x).as_bytes());
        return;
    }
    // Below 4e18, so the signed conversion (one instruction) is exact.
    let scaled = magnitude as i64 as u64;
    let int = scaled / POW10[decimals];
    // Below 10^9, so 32-bit arithmetic suffices for the fraction.
    let mut frac = (scaled % POW10[decimals]) as u32;
    let mut places = decimals;
    if trim {
        if frac == 0 {
            places = 0;
        } else {
            while frac.rem_euclid(10) == 0 {
                frac /= 10;
                places -= 1;
            }
        }
    }
    // Grow the output by a fixed 32 zero bytes (one vector store), write the digits
    // straight into place right to left, then cut to the text's length: no stack
    // buffer, no variable-length copy, no store-forwarding stall.
    let negative = scaled != 0 && x < 0.0;
    let len = usize::from(negative) + digits(int) + if places > 0 { places + 1 } else { 0 };
    let start = out.len();
    out.extend_from_slice(&[0u8; 32]);
    let buf = &mut out[start..start + len];
    let mut i = len;
    let mut left = places;
    while left >= 2 {
        let d = (frac % 100) as usize * 2;
        frac /= 100;
        i -= 2;
        buf[i..i + 2].copy_from_slice(&PAIRS[d..d + 2]);
        left -= 2;
    }
    if left == 1 {
        i -= 1;
        buf[i] = b'0' + (frac % 10) as u8;
    }
    if places > 0 {
        i -= 1;
        buf[i] = b'.';
    }
    i = write_integer(buf, i, int);
    if negative {
        buf[i - 1] = b'-';
    }
    out.truncate(start + len);
}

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
fn write_integer(buf: &mut [u8], mut end: usize, mut v: u64) -> usize {
    while v >= 100 {
        let d = (v % 100) as usize * 2;
        v /= 100;
        end -= 2;
        buf[end..end + 2].copy_from_slice(&PAIRS[d..d + 2]);
    }
    if v >= 10 {
        let d = v as usize * 2;
        end -= 2;
        buf[end..end + 2].copy_from_slice(&PAIRS[d..d + 2]);
    } else {
        end -= 1;
        buf[end] = b'0' + v as u8;
    }
    end
}

/// Append a non-negative integer.
pub(crate) fn push_u64(out: &mut Vec<u8>, v: u64) {
    let mut buf = [0u8; 20];
    let i = write_integer(&mut buf, 20, v);
    out.extend_from_slice(&buf[i..]);
}

/// `push_str` for the byte buffers the writers assemble.
pub(crate) trait PushStr {
    fn push_str(&mut self, s: &str);
}

impl PushStr for Vec<u8> {
    fn push_str(&mut self, s: &str) {
        self.extend_from_slice(s.as_bytes());
    }
}

/// The assembled output as text. Every writer pushes ASCII or whole UTF-8 strings (the
/// only ways in are [`PushStr::push_str`], byte-string literals and the digit writers
/// here), so the bytes are valid UTF-8 by construction. Checking 8 MB again cost a tenth
/// of the JSON export; debug builds (and so the tests) still check.
pub(crate) fn into_string(buf: Vec<u8>) -> String {
    debug_assert!(std::str::from_utf8(&buf).is_ok(), "exports assemble valid UTF-8");
    // SAFETY: see above — every byte comes from a `&str` or is ASCII.
    unsafe { String::from_utf8_unchecked(buf) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixed(x: f64, d: u32) -> String {
        let mut s = Vec::new();
        match d {
            0 => push_fixed::<0>(&mut s, x),
            2 => push_fixed::<2>(&mut s, x),
            4 => push_fixed::<4>(&mut s, x),
            6 => push_fixed::<6>(&mut s, x),
            8 => push_fixed::<8>(&mut s, x),
            _ => unreachable!("test decimals"),
        }
        into_string(s)
    }

    fn trimmed(x: f64, d: u32) -> String {
        let mut s = Vec::new();
        match d {
            0 => push_trimmed::<0>(&mut s, x),
            2 => push_trimmed::<2>(&mut s, x),
            4 => push_trimmed::<4>(&mut s, x),
            6 => push_trimmed::<6>(&mut s, x),
            8 => push_trimmed::<8>(&mut s, x),
            _ => unreachable!("test decimals"),
        }
        into_string(s)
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

    #[test]
    fn trims_trailing_zeros() {
        assert_eq!(trimmed(0.5, 4), "0.5");
        assert_eq!(trimmed(12.0, 4), "12");
        assert_eq!(trimmed(1.0 / 30.0, 6), "0.033333");
        assert_eq!(trimmed(-0.00001, 4), "0");
        assert_eq!(fixed(f64::NAN, 2), "0.00");
        assert_eq!(fixed(-1.0, 2), "-1.00");
        assert_eq!(fixed(1e300, 2).len(), 304);
        for v in [0u64, 7, 10, 99, 100, 12345, u64::MAX] {
            let mut b = Vec::new();
            push_u64(&mut b, v);
            assert_eq!(into_string(b), v.to_string());
        }
    }
}
