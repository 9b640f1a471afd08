//! Floats as text, fast: the digits of `zmij` (the shortest that read back to the same f64, as
//! serde_json writes them), laid out exactly as `std`'s `{}` lays them out (no exponent, no
//! trailing `.0`, `-0` for negative zero), so every text format keeps its bytes and only the time
//! changes: `{}` costs about 2,700 instructions per disk of a CSV line, most of it in the float
//! formatting.

/// Appends `x` to `out` as `format!("{x}")` would, byte for byte.
pub fn push_f64(out: &mut String, x: f64) {
    if may_be_a_tie(x) {
        // Two shortest candidates equally near x: std takes the upper, zmij the even one.
        let _ = std::fmt::Write::write_fmt(out, format_args!("{x}"));
        return;
    }
    let mut buffer = zmij::Buffer::new();
    let text = buffer.format(x);
    if !x.is_finite() {
        out.push_str(text); // "NaN", "inf", "-inf", as std writes them
        return;
    }
    if !text.as_bytes().contains(&b'e') {
        // d.ddd is std's layout already; ddd.0 is std's ddd.
        out.push_str(text.strip_suffix(".0").unwrap_or(text));
        return;
    }
    let (negative, text) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text),
    };
    // zmij writes d.ddd, ddd.0 or d.ddde±x: its digits, and where the decimal point goes.
    let (mantissa, exponent) = match text.split_once('e') {
        Some((m, e)) => (
            m,
            e.parse::<i32>().expect("zmij writes an integer exponent"),
        ),
        None => (text, 0),
    };
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let mut digits = [0u8; 40];
    let mut n = 0;
    for &b in int.as_bytes().iter().chain(frac.as_bytes()) {
        digits[n] = b;
        n += 1;
    }
    let mut point = int.len() as i32 + exponent;
    // Leading and trailing zeros are layout, not digits.
    let lead = digits[..n].iter().take_while(|&&b| b == b'0').count();
    let digits = &digits[lead..n];
    point -= lead as i32;
    let len = digits.len() - digits.iter().rev().take_while(|&&b| b == b'0').count();
    let digits = &digits[..len];
    if negative {
        out.push('-');
    }
    if digits.is_empty() {
        out.push('0');
    } else if point <= 0 {
        out.push_str("0.");
        out.extend(std::iter::repeat_n('0', (-point) as usize));
        out.push_str(ascii(digits));
    } else if point as usize >= digits.len() {
        out.push_str(ascii(digits));
        out.extend(std::iter::repeat_n('0', point as usize - digits.len()));
    } else {
        let (a, b) = digits.split_at(point as usize);
        out.push_str(ascii(a));
        out.push('.');
        out.push_str(ascii(b));
    }
}

fn ascii(digits: &[u8]) -> &str {
    std::str::from_utf8(digits).expect("ASCII digits")
}

/// Whether x could lie exactly halfway between two shortest decimal candidates: only when its
/// exact decimal expansion has 16 to 18 significant digits (the shortest has at most 17, and an
/// expansion of at most 15 digits is itself the shortest, unique, as every 15-digit decimal reads
/// back to itself). With
/// x = m · 2^e, m odd: for e < 0 the expansion's digits are those of m · 5^−e; for e ≥ 0, those of
/// m · 2^e without its trailing zeros. Rare: radii such as 12.5 and grid points have far fewer
/// digits, computed coordinates (full mantissas) far more.
fn may_be_a_tie(x: f64) -> bool {
    // 10^15 ≤ digits < 10^18.
    let in_range = |v: u128| (1_000_000_000_000_000..1_000_000_000_000_000_000).contains(&v);
    let bits = x.to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1 << 52) - 1);
    if exponent == 0x7ff || (exponent == 0 && fraction == 0) {
        return false; // not finite, or zero
    }
    let (mantissa, e) = if exponent == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1 << 52), exponent - 1075)
    };
    let zeros = mantissa.trailing_zeros();
    let (m, e) = ((mantissa >> zeros) as u128, e + zeros as i32);
    if e < 0 {
        // 5^28 > 10^18: m · 5^−e has more than 18 digits.
        -e <= 27 && in_range(m * 5u128.pow((-e) as u32))
    } else {
        // Trailing zeros pair each factor 5 of m with a factor 2.
        let (mut m, mut twos) = (m, e as u32);
        while twos > 0 && m % 5 == 0 {
            m /= 5;
            twos -= 1;
        }
        twos < 60 && in_range(m << twos)
    }
}
