//! Markup shared by every drawing: the one SVG writer (elements, attributes, path data) that
//! pictures and explanation graphs use, numbers written at a fixed precision, and escaped text
//! (also for the storyboard's HTML).

use std::fmt::Write as _;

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

/// An SVG document written element by element: attribute values and text are escaped, numbers
/// written with [`num`] at the document's precision. Nothing writes a line break but
/// [`Svg::nl`], so the caller decides the layout of the text (and keeps its bytes stable).
#[derive(Debug)]
pub struct Svg {
    out: String,
    decimals: usize,
    quotes: Quotes,
    open: Vec<&'static str>,
}

impl Svg {
    /// An empty document whose numbers have `decimals` places and whose text escapes `quotes`.
    pub fn new(decimals: usize, quotes: Quotes) -> Svg {
        Svg { out: String::new(), decimals, quotes, open: Vec::new() }
    }

    /// `x` at this document's precision.
    pub fn num(&self, x: f64) -> String {
        num(x, self.decimals)
    }

    /// The root `<svg>` element, its namespace written; add attributes, then [`Elem::open`].
    pub fn root(&mut self) -> Elem<'_> {
        self.elem("svg").attr("xmlns", "http://www.w3.org/2000/svg")
    }

    /// Start an element `name`: add attributes, then end it with [`Elem::end`] (empty),
    /// [`Elem::text`] (text content) or [`Elem::open`] (children follow, then [`Svg::close`]).
    pub fn elem(&mut self, name: &'static str) -> Elem<'_> {
        self.out.push('<');
        self.out.push_str(name);
        Elem { w: self, name }
    }

    /// Close the innermost open element.
    pub fn close(&mut self) -> &mut Svg {
        if let Some(name) = self.open.pop() {
            let _ = write!(self.out, "</{name}>");
        }
        self
    }

    /// A line break.
    pub fn nl(&mut self) -> &mut Svg {
        self.out.push('\n');
        self
    }

    /// Empty path data spelled in `style`, numbers at this document's precision.
    pub fn path_data(&self, style: PathStyle) -> PathData {
        PathData { d: String::new(), decimals: self.decimals, style }
    }

    /// The text, every element still open closed, each on its own line.
    pub fn finish(mut self) -> String {
        while !self.open.is_empty() {
            self.close().nl();
        }
        self.out
    }
}

/// One element being written by [`Svg::elem`].
#[derive(Debug)]
pub struct Elem<'a> {
    w: &'a mut Svg,
    name: &'static str,
}

impl<'a> Elem<'a> {
    /// Attribute `key` with the text `value`, escaped.
    pub fn attr(self, key: &str, value: &str) -> Elem<'a> {
        let value = escape(value, self.w.quotes);
        let _ = write!(self.w.out, " {key}=\"{value}\"");
        self
    }

    /// Attributes with text values, in order.
    pub fn attrs(self, pairs: &[(&str, &str)]) -> Elem<'a> {
        pairs.iter().fold(self, |e, (k, v)| e.attr(k, v))
    }

    /// Attribute `key` with the number `x`.
    pub fn num(self, key: &str, x: f64) -> Elem<'a> {
        let v = self.w.num(x);
        self.attr(key, &v)
    }

    /// Attribute `key` with the numbers `xs` separated by spaces (a `viewBox`).
    pub fn nums(self, key: &str, xs: &[f64]) -> Elem<'a> {
        let v = xs.iter().map(|&x| self.w.num(x)).collect::<Vec<_>>().join(" ");
        self.attr(key, &v)
    }

    /// End the element empty: `<name .../>`.
    pub fn end(self) -> &'a mut Svg {
        self.w.out.push_str("/>");
        self.w
    }

    /// End the element with `text` (escaped) as its content: `<name ...>text</name>`.
    pub fn text(self, text: &str) -> &'a mut Svg {
        let text = escape(text, self.w.quotes);
        let _ = write!(self.w.out, ">{text}</{}>", self.name);
        self.w
    }

    /// End the start tag; children follow until [`Svg::close`].
    pub fn open(self) -> &'a mut Svg {
        self.w.out.push('>');
        self.w.open.push(self.name);
        self.w
    }
}

/// How [`PathData`] spells its commands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathStyle {
    /// `M1,2 L3,4`: the letter on the first point, a comma inside a point (the pictures).
    Compact,
    /// `M 1 2 C 3 4 5 6 7 8`: every token apart (the explanation graphs).
    Spaced,
}

/// The `d` attribute of a `<path>`, command by command.
#[derive(Clone, Debug)]
pub struct PathData {
    d: String,
    decimals: usize,
    style: PathStyle,
}

impl PathData {
    /// Start a new subpath at `p`.
    pub fn move_to(&mut self, p: [f64; 2]) -> &mut PathData {
        self.command('M', &[p])
    }

    /// A straight line to `p`.
    pub fn line_to(&mut self, p: [f64; 2]) -> &mut PathData {
        self.command('L', &[p])
    }

    /// A cubic Bézier curve through the control points `b`, `c` to `e`.
    pub fn cubic_to(&mut self, b: [f64; 2], c: [f64; 2], e: [f64; 2]) -> &mut PathData {
        self.command('C', &[b, c, e])
    }

    /// The path data.
    pub fn as_str(&self) -> &str {
        &self.d
    }

    fn command(&mut self, letter: char, points: &[[f64; 2]]) -> &mut PathData {
        if !self.d.is_empty() {
            self.d.push(' ');
        }
        self.d.push(letter);
        for (k, p) in points.iter().enumerate() {
            let (x, y) = (num(p[0], self.decimals), num(p[1], self.decimals));
            let _ = match self.style {
                PathStyle::Compact if k == 0 => write!(self.d, "{x},{y}"),
                PathStyle::Compact => write!(self.d, " {x},{y}"),
                PathStyle::Spaced => write!(self.d, " {x} {y}"),
            };
        }
        self
    }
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

    #[test]
    fn writer_nests_escapes_and_closes() {
        let mut w = Svg::new(1, Quotes::Both);
        w.root().nums("viewBox", &[0.0, -0.01, 12.34, 5.0]).open().nl();
        w.elem("g").attr("class", "a'b").open();
        w.elem("rect").num("x", 1.25).attrs(&[("fill", "#fff")]).end();
        w.elem("text").text("x<y").nl();
        w.close().nl();
        let out = w.finish();
        assert_eq!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 12.3 5\">\n<g class=\"a&apos;b\"><rect x=\"1.3\" fill=\"#fff\"/><text>x&lt;y</text>\n</g>\n</svg>\n"
        );
    }

    #[test]
    fn path_data_styles() {
        let w = Svg::new(2, Quotes::Double);
        let mut c = w.path_data(PathStyle::Compact);
        c.move_to([0.0, 1.0]).line_to([2.5, 3.0]).move_to([0.0, 0.0]).cubic_to([1.0, 1.0], [2.0, 2.0], [3.0, 3.0]);
        assert_eq!(c.as_str(), "M0,1 L2.5,3 M0,0 C1,1 2,2 3,3");
        let mut s = w.path_data(PathStyle::Spaced);
        s.move_to([0.0, 1.0]).cubic_to([1.0, 1.0], [2.0, 2.0], [3.0, 3.0]);
        assert_eq!(s.as_str(), "M 0 1 C 1 1 2 2 3 3");
    }
}
