//! Text from a file made safe to print in a message: control characters escaped (a
//! scene's names must not retitle or clear the terminal they are echoed to) and long
//! names shortened (a 10 MB name is shown by its ends).

use std::borrow::Cow;

/// The most characters of a name a message shows whole; longer ones by their ends.
pub(crate) const NAME_CHARS: usize = 64;

/// True for a character a message shows escaped: control characters (C0, DEL, C1),
/// and the invisible ones that reorder or hide text (bidirectional overrides and
/// isolates, zero-width characters, the byte-order mark).
pub(crate) fn hidden(c: char) -> bool {
    c.is_control()
        || matches!(c, '\u{200b}'..='\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}' | '\u{feff}')
}

/// `s` with every hidden character written as `\u{..}`.
pub(crate) fn escaped(s: &str) -> Cow<'_, str> {
    if !s.chars().any(hidden) {
        return Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        if hidden(c) {
            out.push_str(&format!("\\u{{{:x}}}", u32::from(c)));
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// `s` if it has at most [`NAME_CHARS`] characters, else its first and last 28 with
/// the count between.
pub(crate) fn shortened(s: &str) -> Cow<'_, str> {
    let count = s.chars().count();
    if count <= NAME_CHARS {
        return Cow::Borrowed(s);
    }
    let head: String = s.chars().take(28).collect();
    let tail: String = s.chars().skip(count - 28).collect();
    Cow::Owned(format!(
        "{head}...({} more characters)...{tail}",
        count - 56
    ))
}

/// A name as a message shows it: shortened, then escaped.
pub(crate) fn shown(s: &str) -> String {
    escaped(&shortened(s)).into_owned()
}

/// `n` with its digits grouped by commas: 1,048,576.
pub(crate) fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, d) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(d);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped_and_long_names_shortened() {
        assert_eq!(escaped("ball"), "ball");
        assert_eq!(escaped("a\u{1b}]0;pwned\u{7}b"), "a\\u{1b}]0;pwned\\u{7}b");
        assert_eq!(escaped("x\u{202e}y\u{feff}"), "x\\u{202e}y\\u{feff}");
        let long = "n".repeat(100_000);
        let short = shortened(&long);
        assert!(short.len() < 100, "{short}");
        assert!(short.contains("99944 more characters"), "{short}");
        assert_eq!(shortened("short"), "short");
        assert_eq!(grouped(0), "0");
        assert_eq!(grouped(999), "999");
        assert_eq!(grouped(1_048_576), "1,048,576");
        assert_eq!(
            shown(&format!("{}\u{1b}", "é".repeat(70)))
                .matches('é')
                .count(),
            55
        );
    }
}
