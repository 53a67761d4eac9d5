//! Input echoed in a message, bounded: a file, a robot or a flag can hand goalbabble text of any
//! length, and a message shows at most [`ECHO_MAX`] characters of it, with its control characters
//! escaped (no terminal escapes, no line breaks of its own).

/// How many characters of an input a message shows.
pub const ECHO_MAX: usize = 200;

/// `text` to show in a message: control characters escaped, at most `max` characters shown,
/// followed by "… (N characters)" when it was cut.
pub fn echo_max(text: &str, max: usize) -> String {
    let mut out = String::new();
    let mut shown = 0;
    for c in text.chars() {
        // An escaped control character (`\u{0}`) counts as the characters it is shown as.
        let width = if c.is_control() { c.escape_default().count() } else { 1 };
        if shown + width > max {
            out.push_str(&format!("… ({} characters)", text.chars().count()));
            break;
        }
        shown += width;
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// A number to show in a message: the shortest decimals that read back exactly, in exponent
/// form when it is large or small (`1e308`, not 309 digits; `2.5e-7`).
pub fn number(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e6).contains(&a) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// How many characters of one part of an error message (one cause of its chain) are shown.
pub const MESSAGE_MAX: usize = 1000;

/// A message (which may hold line breaks of its own) bounded: every run of more than
/// [`ECHO_MAX`] characters without a space cut to that, then the whole to at most `max`
/// characters, each cut marked "… (N characters)". The last bound on what an error echoes, for
/// inputs that reached a message without [`echo`]: the words around a long value (what was
/// wrong, what was expected) stay.
pub fn message(text: &str, max: usize) -> String {
    let mut out = String::with_capacity(text.len().min(4 * max));
    let mut word = String::new();
    let mut word_chars = 0;
    let flush = |out: &mut String, word: &mut String, chars: &mut usize| {
        if *chars > ECHO_MAX {
            let cut: String = word.chars().take(ECHO_MAX).collect();
            out.push_str(&format!("{cut}… ({chars} characters)"));
        } else {
            out.push_str(word);
        }
        word.clear();
        *chars = 0;
    };
    for c in text.chars() {
        if c.is_whitespace() {
            flush(&mut out, &mut word, &mut word_chars);
            out.push(c);
        } else {
            word_chars += 1;
            if word_chars <= ECHO_MAX {
                word.push(c);
            }
        }
    }
    flush(&mut out, &mut word, &mut word_chars);
    match out.char_indices().nth(max) {
        Some((cut, _)) => format!("{}… ({} characters)", &out[..cut], text.chars().count()),
        None => out,
    }
}

/// [`echo_max`] with [`ECHO_MAX`] characters.
pub fn echo(text: &str) -> String {
    echo_max(text, ECHO_MAX)
}

/// How many values of a vector a message shows.
pub const VALUES_MAX: usize = 10;

/// A vector to show in a message: its first [`VALUES_MAX`] values (each as [`number`]), followed
/// by "… (N values)" when it was cut.
pub fn values(v: &[f64]) -> String {
    let shown: Vec<String> = v.iter().take(VALUES_MAX).map(|&x| number(x)).collect();
    let more = if v.len() > VALUES_MAX {
        format!(", … ({} values)", v.len())
    } else {
        String::new()
    };
    format!("[{}{more}]", shown.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_vector_shows_its_first_values_and_its_length() {
        assert_eq!(values(&[0.5, f64::NAN]), "[0.5, NaN]");
        let long = values(&vec![1.0; 100_000]);
        assert_eq!(long, "[1, 1, 1, 1, 1, 1, 1, 1, 1, 1, … (100000 values)]");
    }

    #[test]
    fn echoes_are_bounded_and_escaped() {
        assert_eq!(echo("j1"), "j1");
        assert_eq!(echo("a\nb\x1b[2J"), "a\\nb\\u{1b}[2J");
        let long = "é".repeat(5_000_000);
        let e = echo(&long);
        assert!(
            e.starts_with(&"é".repeat(ECHO_MAX)) && e.ends_with("… (5000000 characters)"),
            "{}",
            &e[..50]
        );
        assert!(e.len() < 1000);
        assert_eq!(echo_max("abcdef", 3), "abc… (6 characters)");
        assert_eq!(echo_max("abc", 3), "abc");
        // Escaped control characters count as what is shown: 2 000 NULs are not 12 000 characters.
        let nuls = echo(&format!("0.{}1", "\0".repeat(2000)));
        assert!(
            nuls.starts_with("0.\\u{0}") && nuls.chars().count() <= ECHO_MAX + 30,
            "{nuls}"
        );
        assert_eq!(message("line one\nline two", 12), "line one\nlin… (17 characters)");
        assert_eq!(message("short", MESSAGE_MAX), "short");
        let long = format!("the value \"{}\" should be a number", "a".repeat(5_000_000));
        let m = message(&long, MESSAGE_MAX);
        assert!(
            m.ends_with("… (5000002 characters) should be a number") && m.len() < 300,
            "{m}"
        );
        assert_eq!(number(1e308), "1e308");
        assert_eq!(number(-2.5e-7), "-2.5e-7");
        assert_eq!(number(0.065), "0.065");
        assert_eq!(number(123456.0), "123456");
        assert_eq!(number(f64::NAN), "NaN");
    }

    proptest::proptest! {
        // A fixed seed: every run checks the same texts.
        #![proptest_config(proptest::prelude::ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(7),
            ..Default::default()
        })]

        #[test]
        fn a_message_is_bounded_and_a_short_one_unchanged(text in "(\\PC{0,300}|[a-z ]{0,50}|x{300,2000}|[\\x00-\\x1f]{0,400})", max in 10usize..2000) {
            let m = message(&text, max);
            // The cut's mark adds "… (N characters)".
            proptest::prop_assert!(m.chars().count() <= max + 30, "{} > {max}", m.chars().count());
            let long_word = text.split_whitespace().any(|w| w.chars().count() > ECHO_MAX);
            if text.chars().count() <= max && !long_word {
                proptest::prop_assert_eq!(&m, &text);
            }
            let e = echo(&text);
            proptest::prop_assert!(!e.chars().any(char::is_control));
            proptest::prop_assert!(e.chars().count() <= ECHO_MAX + 30, "{} shown", e.chars().count());
        }
    }
}
