//! The fast parse of a packing file's particle list: most of a large packing file is its
//! `particles` array, whose numbers serde_json's exact float parser reads at about 130 ns each
//! (10⁶ disks: 0.65 s). This reads that array by hand, in the layout grainpack writes (the five
//! fields in their order, any JSON whitespace), with the standard library's float parser, which
//! rounds correctly as serde_json's `float_roundtrip` does, and leaves the rest of the file to
//! serde. Anything else (another field order, an escape in a key, a sign on an integer, a
//! number out of range) makes it give up, and the file is parsed by serde as a whole, which
//! accepts or names the fault exactly as before: the fast parse never decides what a file means.

use crate::packing::{Packing, Particle};

/// The packing in `bytes`, or `None` where the fast parse gives up (serde then parses it all).
pub(crate) fn parse_packing(bytes: &[u8]) -> Option<Packing> {
    let (span, particles) = find_particles(bytes)?;
    // The file with `[]` for its particle list: small, whatever the disks.
    let mut rest = Vec::with_capacity(bytes.len() - span.len() + 2);
    rest.extend_from_slice(&bytes[..span.start]);
    rest.extend_from_slice(b"[]");
    rest.extend_from_slice(&bytes[span.end..]);
    let mut packing: Packing = serde_json::from_slice(&rest).ok()?;
    packing.particles = particles;
    Some(packing)
}

/// The byte range of the top-level `particles` value and its particles.
fn find_particles(bytes: &[u8]) -> Option<(std::ops::Range<usize>, Vec<Particle>)> {
    let mut s = Scanner { bytes, at: 0 };
    s.white();
    s.expect(b'{')?;
    let mut found = None;
    loop {
        s.white();
        let key = s.plain_string()?;
        s.white();
        s.expect(b':')?;
        s.white();
        let start = s.at;
        if key == b"particles" {
            // A second list is serde's to refuse.
            if found.is_some() {
                return None;
            }
            let particles = s.particles()?;
            found = Some((start..s.at, particles));
        } else {
            s.skip_value()?;
        }
        s.white();
        match s.next()? {
            b',' => continue,
            b'}' => break,
            _ => return None,
        }
    }
    found
}

struct Scanner<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Scanner<'a> {
    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.at).copied()
    }

    fn next(&mut self) -> Option<u8> {
        let b = self.peek()?;
        self.at += 1;
        Some(b)
    }

    fn expect(&mut self, b: u8) -> Option<()> {
        (self.next()? == b).then_some(())
    }

    fn white(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\n' | b'\r' | b'\t')) {
            self.at += 1;
        }
    }

    /// A string without escapes, its content; `None` for an escape (serde's to decode).
    fn plain_string(&mut self) -> Option<&'a [u8]> {
        self.expect(b'"')?;
        let start = self.at;
        loop {
            match self.next()? {
                b'"' => return Some(&self.bytes[start..self.at - 1]),
                b'\\' => return None,
                c if c < 0x20 => return None,
                _ => {}
            }
        }
    }

    /// Steps over any value, strings with escapes and nested lists included. Only its extent
    /// matters: serde parses it afterwards.
    fn skip_value(&mut self) -> Option<()> {
        let mut depth = 0usize;
        loop {
            match self.peek()? {
                b'"' => {
                    self.at += 1;
                    loop {
                        match self.next()? {
                            b'"' => break,
                            b'\\' => {
                                self.next()?;
                            }
                            _ => {}
                        }
                    }
                }
                b'{' | b'[' => {
                    depth += 1;
                    self.at += 1;
                }
                b'}' | b']' => {
                    depth = depth.checked_sub(1)?;
                    self.at += 1;
                }
                b',' if depth == 0 => return Some(()),
                _ => self.at += 1,
            }
            if depth == 0 && matches!(self.peek(), Some(b',' | b'}') | None) {
                return Some(());
            }
        }
    }

    /// `[ {particle}, … ]` in grainpack's layout.
    fn particles(&mut self) -> Option<Vec<Particle>> {
        self.expect(b'[')?;
        // About 100 bytes a particle in the pretty layout: one allocation for most files.
        let mut particles = Vec::with_capacity(self.bytes.len().saturating_sub(self.at) / 100);
        self.white();
        if self.peek()? == b']' {
            self.at += 1;
            return Some(particles);
        }
        loop {
            self.white();
            particles.push(self.particle()?);
            self.white();
            match self.next()? {
                b',' => continue,
                b']' => return Some(particles),
                _ => return None,
            }
        }
    }

    fn particle(&mut self) -> Option<Particle> {
        self.expect(b'{')?;
        let x = self.field(b"x", Self::float)?;
        self.comma()?;
        let y = self.field(b"y", Self::float)?;
        self.comma()?;
        let r = self.field(b"r", Self::float)?;
        self.comma()?;
        let drop_x = self.field(b"drop_x", Self::float)?;
        self.comma()?;
        let draw = self.field(b"draw", Self::index)?;
        self.white();
        self.expect(b'}')?;
        Some(Particle {
            x,
            y,
            r,
            drop_x,
            draw,
        })
    }

    fn comma(&mut self) -> Option<()> {
        self.white();
        self.expect(b',')
    }

    /// `"name": value`, any whitespace around the colon.
    fn field<T>(&mut self, name: &[u8], value: fn(&mut Self) -> Option<T>) -> Option<T> {
        self.white();
        // The key compared in place: no escape can hide in it, as its bytes match exactly.
        let key = self.bytes.get(self.at..self.at + name.len() + 2)?;
        if key[0] != b'"' || &key[1..=name.len()] != name || key[name.len() + 1] != b'"' {
            return None;
        }
        self.at += name.len() + 2;
        self.white();
        self.expect(b':')?;
        self.white();
        value(self)
    }

    /// A JSON number as an f64, correctly rounded; `None` for a number serde might read
    /// otherwise: out of range, or an integer with a sign (serde reads `-0` as +0).
    ///
    /// The digits are gathered as they are checked; a mantissa up to 2⁵³ with a power of ten
    /// up to 10²² is exact in f64, so one product or quotient rounds correctly (Clinger 1990,
    /// the fast path of every correct parser); a longer mantissa with decimals is divided exactly
    /// ([`exact_quotient`]). Other numbers go to the standard parser.
    fn float(&mut self) -> Option<f64> {
        const POWERS: [f64; 23] = [
            1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
            1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
        ];
        let start = self.at;
        let negative = self.peek()? == b'-';
        if negative {
            self.at += 1;
        }
        // Up to 19 digits fit a u64; more make the mantissa inexact (`long`).
        let (mut mantissa, mut digits, mut long) = (0u64, 0u32, false);
        let mut take = |d: u8| {
            if digits < 19 {
                mantissa = mantissa * 10 + u64::from(d - b'0');
                digits += u32::from(mantissa != 0);
            } else {
                long = true;
            }
        };
        match self.next()? {
            b'0' => {}
            d @ b'1'..=b'9' => {
                take(d);
                while let Some(d @ b'0'..=b'9') = self.peek() {
                    take(d);
                    self.at += 1;
                }
            }
            _ => return None,
        }
        let mut integer = true;
        let mut exponent: i64 = 0;
        if self.peek() == Some(b'.') {
            self.at += 1;
            integer = false;
            let first = self.at;
            while let Some(d @ b'0'..=b'9') = self.peek() {
                take(d);
                exponent -= 1;
                self.at += 1;
            }
            if self.at == first {
                return None;
            }
        }
        if matches!(self.peek(), Some(b'e' | b'E')) {
            self.at += 1;
            integer = false;
            let sign = match self.peek() {
                Some(b'-') => {
                    self.at += 1;
                    -1
                }
                Some(b'+') => {
                    self.at += 1;
                    1
                }
                _ => 1,
            };
            let first = self.at;
            let mut e: i64 = 0;
            while let Some(d @ b'0'..=b'9') = self.peek() {
                e = (e * 10 + i64::from(d - b'0')).min(1 << 40);
                self.at += 1;
            }
            if self.at == first {
                return None;
            }
            exponent += sign * e;
        }
        if integer && negative {
            return None;
        }
        let value = if !long && mantissa <= 1 << 53 && exponent.unsigned_abs() <= 22 {
            let m = mantissa as f64;
            let p = POWERS[exponent.unsigned_abs() as usize];
            let v = if exponent >= 0 { m * p } else { m / p };
            if negative {
                -v
            } else {
                v
            }
        } else if let Some(v) = (!long && exponent < 0)
            .then(|| exact_quotient(mantissa, exponent.unsigned_abs()))
            .flatten()
        {
            if negative {
                -v
            } else {
                v
            }
        } else {
            // The grammar above admits ASCII only.
            std::str::from_utf8(&self.bytes[start..self.at])
                .ok()?
                .parse()
                .ok()?
        };
        value.is_finite().then_some(value)
    }

    /// A non-negative JSON integer that fits a usize.
    fn index(&mut self) -> Option<usize> {
        let mut n: usize = match self.next()? {
            b'0' => 0,
            d @ b'1'..=b'9' => usize::from(d - b'0'),
            _ => return None,
        };
        if n > 0 {
            while let Some(d @ b'0'..=b'9') = self.peek() {
                n = n.checked_mul(10)?.checked_add(usize::from(d - b'0'))?;
                self.at += 1;
            }
        }
        if matches!(self.peek(), Some(b'.' | b'e' | b'E' | b'0'..=b'9')) {
            return None;
        }
        Some(n)
    }
}

/// m / 10^k correctly rounded (to nearest, ties to even) for the numbers Clinger's fast path
/// leaves out that a packing file is full of: 17-digit mantissas above 2⁵³ (half the shortest
/// digits of a random coordinate) with up to 21 decimals. Exact integer arithmetic: the quotient
/// m·2^s / 10^k to 55 or 56 bits, its low bits and the remainder deciding the rounding, where
/// the standard parser read the digits again (0.15 s of a 10⁶-disk file). `None` for m = 0,
/// m ≥ 2⁵⁷, k = 0 or k > 21, which the standard parser takes.
fn exact_quotient(m: u64, k: u64) -> Option<f64> {
    if m == 0 || m >> 57 != 0 || k == 0 || k > 21 {
        return None;
    }
    let bits = |x: u128| 128 - x.leading_zeros();
    let d = 10u128.pow(k as u32); // below 2⁷⁰
                                  // m·2^s / d lies in (2⁵⁴, 2⁵⁶); m·2^s stays below 2^(55 + bits(d)) ≤ 2¹²⁵.
    let s = 55 + bits(d) - bits(u128::from(m));
    let n = u128::from(m) << s;
    let (q, r) = (n / d, n % d);
    let extra = bits(q) - 53; // 2 or 3 bits below the 53 kept
    let mut significand = (q >> extra) as u64;
    let (rest, half) = (q & ((1 << extra) - 1), 1u128 << (extra - 1));
    if rest > half || (rest == half && (r != 0 || significand & 1 == 1)) {
        significand += 1; // at most 2⁵³, still exact
    }
    // significand · 2^(extra − s): a power of two scales exactly, and the value, at least
    // 2⁵³ / 10²¹, is far from the subnormals.
    // 2^(extra − s) built from its exponent bits (powi is a library call).
    let scale = f64::from_bits(((1023 + extra as i64 - s as i64) as u64) << 52);
    Some(significand as f64 * scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Marsaglia's xorshift64 from `state`: reproducible test numbers without a dependency.
    fn xorshift(mut state: u64) -> impl FnMut() -> u64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        }
    }

    /// The fast parse and serde agree, or the fast parse gives up.
    fn agrees(text: &str) {
        let serde: Option<Packing> = serde_json::from_str(text).ok();
        if let Some(fast) = parse_packing(text.as_bytes()) {
            let serde = serde.expect("the fast parse accepted what serde refuses");
            assert_eq!(fast, serde, "{text}");
            for (a, b) in fast.particles.iter().zip(&serde.particles) {
                for (u, v) in [(a.x, b.x), (a.y, b.y), (a.r, b.r), (a.drop_x, b.drop_x)] {
                    assert_eq!(u.to_bits(), v.to_bits(), "{text}");
                }
            }
        }
    }

    fn file(particles: &str) -> String {
        format!(
            r#"{{"format": "grainpack-packing/1", "method": "hand", "box": {{"width": 250.0, "height": 125.0, "overfill": 10.0}}, "particles": {particles}, "discarded": []}}"#
        )
    }

    #[test]
    fn grainpack_layout_is_read_fast_and_exactly() {
        let mut packing = Packing::new("hand", crate::packing::BoxSpec::default());
        for (i, x) in [20.0, 0.1 + 0.2, 1e-300, 123456.789e-3, 2.0f64.sqrt()]
            .into_iter()
            .enumerate()
        {
            packing.particles.push(Particle {
                x,
                y: 10.0 + i as f64,
                r: 10.0,
                drop_x: -x,
                draw: i * 7,
            });
        }
        let text = crate::io::packing_to_json(&packing);
        let fast = parse_packing(text.as_bytes()).expect("grainpack's own layout");
        assert_eq!(fast, packing);
        agrees(&text);
    }

    #[test]
    fn numbers_are_read_as_the_standard_parser_reads_them() {
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15u64);
        let mut texts: Vec<String> = Vec::new();
        for _ in 0..20_000 {
            let bits = next();
            let x = f64::from_bits(bits);
            if x.is_finite() {
                texts.push(format!("{x}"));
                texts.push(format!("{x:e}"));
            }
            // Packing-like values: millimetres with every digit count.
            let mm = (next() % 10_000_000) as f64 / 10f64.powi((next() % 18) as i32);
            texts.push(format!("{mm}"));
            texts.push(format!("{}", mm + 0.1));
            texts.push(format!(
                "{}.{}",
                next() % 100_000,
                next() % 1_000_000_000_000
            ));
            texts.push(format!("{}e-{}", next() % (1 << 54), next() % 30));
            texts.push(format!(
                "-{}.{:0>19}",
                next() % 1000,
                next() % 10_000_000_000_000_000
            ));
        }
        for text in &texts {
            let mut scanner = Scanner {
                bytes: text.as_bytes(),
                at: 0,
            };
            let fast = scanner.float();
            let std: f64 = text.parse().unwrap();
            match fast {
                Some(v) => {
                    assert_eq!(v.to_bits(), std.to_bits(), "{text}");
                    assert_eq!(scanner.at, text.len(), "{text}");
                }
                None => assert!(
                    !std.is_finite() || (!text.contains(['.', 'e']) && text.starts_with('-')),
                    "{text} refused"
                ),
            }
        }
    }

    #[test]
    fn long_mantissas_are_divided_exactly_ties_to_even() {
        let mut next = xorshift(0x2545_f491_4f6c_dd1du64);
        let mut texts = Vec::new();
        for _ in 0..200_000 {
            // Above 2⁵³, below 2⁵⁷, with 1 to 21 decimals: the exact division's range.
            let m = (1u64 << 53) + next() % ((1 << 57) - (1 << 53));
            let k = 1 + next() % 21;
            texts.push((m, k));
        }
        // Exactly halfway between two doubles: (2a + 1) · 2⁻¹ · 10 / 10 with 2a + 1 of 54 bits,
        // written with one decimal; and its neighbours a unit of the last digit away.
        for _ in 0..20_000 {
            let odd = ((1u64 << 53) + next() % (1 << 53)) | 1;
            for m in [odd * 5 - 1, odd * 5, odd * 5 + 1] {
                texts.push((m, 1));
            }
        }
        for (m, k) in texts {
            let digits = format!("{m:0>width$}", width = k as usize + 1);
            let (int, frac) = digits.split_at(digits.len() - k as usize);
            let text = format!("{int}.{frac}");
            let std: f64 = text.parse().unwrap();
            assert_eq!(
                exact_quotient(m, k).map(f64::to_bits),
                Some(std.to_bits()),
                "{text}"
            );
        }
        assert_eq!(exact_quotient(0, 3), None);
        assert_eq!(exact_quotient(1 << 57, 3), None);
        assert_eq!(exact_quotient(1 << 54, 22), None);
    }

    #[test]
    fn anything_unusual_is_left_to_serde() {
        let one = |fields: &str| file(&format!("[{{{fields}}}]"));
        let cases = [
            one(r#""x": 1, "y": 2, "r": 3, "drop_x": 4, "draw": 5"#),
            one(r#""x": -0, "y": 2, "r": 3, "drop_x": 4, "draw": 5"#),
            one(r#""x": -0.0, "y": 2e1, "r": 3E-1, "drop_x": 4.5e+2, "draw": 0"#),
            one(r#""y": 2, "x": 1, "r": 3, "drop_x": 4, "draw": 5"#),
            one(r#""x": 1e400, "y": 2, "r": 3, "drop_x": 4, "draw": 5"#),
            one(r#""x": 1, "y": 2, "r": 3, "drop_x": 4, "draw": 5.0"#),
            one(r#""x": 1, "y": 2, "r": 3, "drop_x": 4, "draw": -5"#),
            one(r#""x": 1, "y": 2, "r": 3, "drop_x": 4, "draw": 99999999999999999999999"#),
            one(r#""x": 1, "y": 2, "r": 3, "drop_x": 4, "draw": 5, "z": 1"#),
            one(r#""x": 01, "y": 2, "r": 3, "drop_x": 4, "draw": 5"#),
            one(r#""x": 1., "y": 2, "r": 3, "drop_x": 4, "draw": 5"#),
            one(r#""\u0078": 1, "y": 2, "r": 3, "drop_x": 4, "draw": 5"#),
            one(r#""x": "1", "y": 2, "r": 3, "drop_x": 4, "draw": 5"#),
            file("[]"),
            file("[ ]"),
            file("null"),
            file(r#"[{"x": 1, "y": 2, "r": 3, "drop_x": 4, "draw": 5},]"#),
            file(r#"[{"x": 1, "y": 2, "r": 3, "drop_x": 4, "draw": 5}]"#)
                .replace(r#""discarded": []"#, r#""discarded": [], "particles": []"#),
            file(r#"[{"x": 1, "y": 2, "r": 3, "drop_x": 4, "draw": 5}]"#)
                .replace("\"method\": \"hand\"", "\"method\": \"h\\\"and\\\\\""),
            file(r#"[{"x": 1, "y": 2, "r": 3, "drop_x": 4, "draw": 5}]"#).replace('}', ""),
        ];
        for text in &cases {
            agrees(text);
            // Every prefix too: a file cut short anywhere.
            for cut in 0..text.len() {
                agrees(&text[..cut]);
            }
        }
    }
}
