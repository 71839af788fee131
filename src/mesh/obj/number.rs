//! Numbers in OBJ words: floats through `fast-float2`, read in place, and indices.

/// The number at the start of `text`, and how many bytes it takes: for a word that is just
/// that number, exactly `str::parse::<f32>`'s value (tested, bit for bit); the caller checks
/// that the word ends there.
pub(super) fn float_prefix(text: &[u8]) -> Option<(f32, usize)> {
    fast_float2::parse_partial::<f32, _>(text).ok()
}

/// An index as `i64::from_str` reads it: an optional sign, then digits.
pub(super) fn index(word: &[u8]) -> Option<i64> {
    let (negative, digits) = match word.first()? {
        b'-' => (true, &word[1..]),
        b'+' => (false, &word[1..]),
        _ => (false, word),
    };
    if digits.is_empty() || digits.len() > 18 {
        // 18 digits cannot overflow; longer ones (leading zeros, or out of range) are rare.
        return std::str::from_utf8(word).ok()?.parse().ok();
    }
    let mut value: i64 = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        value = value * 10 + i64::from(d - b'0');
    }
    Some(if negative { -value } else { value })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A word as the reader takes it: a number only if the number is the whole word.
    fn word_value(word: &str) -> Option<f32> {
        float_prefix(word.as_bytes())
            .filter(|&(_, length)| length == word.len())
            .map(|(value, _)| value)
    }

    #[track_caller]
    fn same_as_std(word: &str) {
        let want = word.parse::<f32>().ok().map(f32::to_bits);
        assert_eq!(word_value(word).map(f32::to_bits), want, "{word:?}");
    }

    /// SplitMix64.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
    }

    #[test]
    fn tricky_numbers_read_as_the_standard_parser_reads_them() {
        for word in [
            "0",
            "-0",
            "+0",
            "0.0",
            "-0.000",
            "1",
            "-1",
            "00012",
            "1.",
            ".5",
            "-.5",
            "+.5e-3",
            "1e5",
            "1E+5",
            "1e-5",
            "2.5e0",
            "0.00314158749",
            "0.999995065",
            "-3.94773136e-05",
            "3.4028235e38",
            "3.4028236e38",
            "3.5e38",
            "1e38",
            "1e39",
            "1.17549435e-38",
            "1e-38",
            "1e-45",
            "7e-46",
            "1e-50",
            "16777217",
            "16777219",
            "9007199254740993",
            "1234567890123456789",
            "12345678901234567890",
            "0.1",
            "0.2",
            "0.3",
            "1e22",
            "1e23",
            "1e-22",
            "1e-23",
            "33554434",
            "33554435",
            "0.50000002980232238769531",
            "1.00000005960464477539",
            "1e309",
            "1e-320",
            "1e99999",
            "1e-99999",
            "340282366920938463463374607431768211456",
            "inf",
            "-inf",
            "+inf",
            "INF",
            "Infinity",
            "-infinity",
            "infinit",
            "infx",
            "nan",
            "NaN",
            "-nan",
            "+nan",
            "nanx",
            "",
            ".",
            "-",
            "+",
            "e5",
            ".e5",
            "1e",
            "1e+",
            "1e-",
            "1.5.5",
            "1..5",
            "--1",
            "+-1",
            "0x10",
            "1_000",
            "1,5",
            " 1",
            "1 ",
            "١",
            "1e5e5",
            "0000000000000000000000001.5",
            "0.000000000000000000000000000000000000000000001401298464324817070923729583",
        ] {
            same_as_std(word);
        }
    }

    #[test]
    fn random_numbers_read_as_the_standard_parser_reads_them() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for _ in 0..200_000 {
            let digits = 1 + rng.below(25) as usize;
            let mut text: String = (0..digits)
                .map(|_| char::from(b'0' + rng.below(10) as u8))
                .collect();
            let point = rng.below(digits as u64 + 2) as usize;
            if point <= digits {
                text.insert(point, '.');
            }
            match rng.below(4) {
                0 => text.insert(0, '-'),
                1 => text.insert(0, '+'),
                _ => {}
            }
            if rng.below(2) == 0 {
                let e = rng.below(101) as i64 - 50;
                let mark = ["e", "E", "e+"][rng.below(3) as usize];
                text.push_str(&format!("{mark}{e}"));
            }
            same_as_std(&text);
        }
        // Every f32's shortest and exponent forms, and the midpoints between neighbours
        // written exactly and a hair to either side (where rounding is decided).
        for _ in 0..50_000 {
            let bits = rng.below(0x7f80_0000) as u32;
            let x = f32::from_bits(bits);
            same_as_std(&format!("{x}"));
            same_as_std(&format!("{x:e}"));
            same_as_std(&format!("{:.9e}", -x));
            let (a, b) = (f64::from(x), f64::from(f32::from_bits(bits + 1)));
            let mid = (a + b) / 2.0;
            for v in [mid, mid * (1.0 + 1e-16), mid * (1.0 - 1e-16)] {
                same_as_std(&format!("{v:e}"));
                same_as_std(&format!("{v}"));
            }
        }
        // Random bytes of a number's alphabet: what is refused is refused by both.
        let alphabet = b"0123456789.eE+-infatyINF";
        for _ in 0..100_000 {
            let length = 1 + rng.below(8) as usize;
            let word: String = (0..length)
                .map(|_| char::from(alphabet[rng.below(alphabet.len() as u64) as usize]))
                .collect();
            same_as_std(&word);
        }
    }

    #[test]
    fn indices_read_as_the_standard_parser_reads_them() {
        for word in [
            "1",
            "+1",
            "-1",
            "0",
            "-0",
            "12",
            "007",
            "",
            "-",
            "+",
            "1x",
            "x",
            "1.0",
            " 1",
            "999999999999999999",
            "9223372036854775807",
            "9223372036854775808",
            "-9223372036854775808",
            "-9223372036854775809",
            "0000000000000000000001",
            "99999999999999999999",
        ] {
            assert_eq!(index(word.as_bytes()), word.parse::<i64>().ok(), "{word:?}");
        }
    }
}
