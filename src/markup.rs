//! What the SVG writers (pictures, explanation graphs) and the storyboard's HTML share: numbers written at a fixed precision, and escaped text.

/// `x` rounded to `decimals` places, without trailing zeros, a trailing `.` or a negative zero
/// (anything not finite is written 0): `num(12.30, 2) == "12.3"`, `num(-0.004, 2) == "0"`.
pub fn num(x: f64, decimals: usize) -> String {
    let scale = 10f64.powi(decimals as i32);
    let r = (x * scale).round() / scale;
    let r = if r == 0.0 || !r.is_finite() { 0.0 } else { r };
    let t = format!("{r:.decimals$}");
    if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    }
}

/// Which characters [`escape`] replaces besides `&`, `<`, `>` and `"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quotes {
    /// Double quotes only: enough for text and double-quoted attributes.
    Double,
    /// Apostrophes too (`&apos;`), as the explanation graph has always written them.
    Both,
}

/// Text escaped for XML (and HTML) content and double-quoted attributes.
pub fn escape(text: &str, quotes: Quotes) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' if quotes == Quotes::Both => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_drop_trailing_zeros_and_negative_zero() {
        assert_eq!(num(12.0, 2), "12");
        assert_eq!(num(12.3, 2), "12.3");
        assert_eq!(num(12.345, 1), "12.3");
        assert_eq!(num(100.0, 1), "100");
        assert_eq!(num(-0.004, 2), "0");
        assert_eq!(num(f64::NAN, 1), "0");
        assert_eq!(num(-7.25, 1), "-7.3");
    }

    #[test]
    fn escapes() {
        assert_eq!(escape("a<b & \"c\" 'd'", Quotes::Double), "a&lt;b &amp; &quot;c&quot; 'd'");
        assert_eq!(escape("'d'", Quotes::Both), "&apos;d&apos;");
    }
}
