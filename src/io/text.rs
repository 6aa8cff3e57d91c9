//! Scanning of the text formats: lines, whitespace-separated tokens, numbers.

/// The whitespace of the text formats (space, tab, CR, LF, vertical tab, form feed).
#[inline]
pub fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n' | 0x0b | 0x0c)
}

/// The whitespace-separated tokens of `line`.
#[inline]
pub fn tokens(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|&b| is_space(b)).filter(|t| !t.is_empty())
}

/// `token` as f64 (decimal, exponent, `inf`, `nan`), or `None`.
#[inline]
pub fn parse_f64(token: &[u8]) -> Option<f64> {
    std::str::from_utf8(token).ok()?.parse().ok()
}

/// `token` as an integer, or `None`.
#[inline]
pub fn parse_i64(token: &[u8]) -> Option<i64> {
    std::str::from_utf8(token).ok()?.parse().ok()
}

/// `line` as messages quote it: trimmed, at most 60 characters, in single quotes.
pub fn quote(line: &[u8]) -> String {
    let text = String::from_utf8_lossy(line);
    let text: String = text.trim().chars().take(60).collect();
    format!("'{}'", text.replace('\r', "\\r"))
}
