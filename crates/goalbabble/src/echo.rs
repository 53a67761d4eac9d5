//! Input echoed in a message, bounded: a file, a robot or a flag can hand goalbabble text of any
//! length, and a message shows at most [`ECHO_MAX`] characters of it, with its control characters
//! escaped (no terminal escapes, no line breaks of its own).

/// How many characters of an input a message shows.
pub const ECHO_MAX: usize = 200;

/// `text` to show in a message: control characters escaped, at most `max` characters of it,
/// followed by "… (N characters)" when it was cut.
pub fn echo_max(text: &str, max: usize) -> String {
    let mut out = String::new();
    for (shown, c) in text.chars().enumerate() {
        if shown == max {
            out.push_str(&format!("… ({} characters)", text.chars().count()));
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// [`echo_max`] with [`ECHO_MAX`] characters.
pub fn echo(text: &str) -> String {
    echo_max(text, ECHO_MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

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
    }
}
