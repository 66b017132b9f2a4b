//! SVG text of a [`Drawing`]: byte-stable (coordinates rounded to 0.01 mm, fixed order), one
//! group per piece with its edges and its features as separate paths, labels on top.

use std::fmt::Write;

use super::{Bounds, Drawing, Stroke};

/// How to lay a drawing out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SvgConfig {
    /// The region of the drawing plane to show; `None`: the drawing's own bounds. A
    /// storyboard passes the union over its frames so that nothing jumps between frames.
    pub frame: Option<Bounds>,
    /// Width of the picture in pixels (its height follows the frame's aspect).
    pub width_px: f64,
    /// What the picture is framed on when `frame` is `None`.
    pub fit: super::Framing,
}

impl Default for SvgConfig {
    fn default() -> SvgConfig {
        SvgConfig { frame: None, width_px: 800.0, fit: super::Framing::Subject }
    }
}

/// The frame shown for `d` under `cfg`: its bounds with a margin, in drawing millimetres.
pub(crate) fn viewport(d: &Drawing, cfg: &SvgConfig) -> Bounds {
    let mut b = cfg.frame.unwrap_or_else(|| d.framed(cfg.fit));
    if b.is_empty() {
        b = Bounds { min: [0.0, 0.0], max: [100.0, 100.0] };
    }
    let m = 0.06 * b.width().max(b.height()).max(1.0);
    Bounds { min: [b.min[0] - m, b.min[1] - m], max: [b.max[0] + m, b.max[1] + m] }
}

/// Line width and label size for a viewport, in drawing millimetres.
pub(crate) fn scales(vp: &Bounds) -> (f64, f64) {
    let size = vp.width().max(vp.height());
    (size / 600.0, size / 40.0)
}

/// The SVG document of a drawing.
pub fn svg(d: &Drawing, cfg: &SvgConfig) -> String {
    let vp = viewport(d, cfg);
    let (line, font) = scales(&vp);
    let height_px = cfg.width_px * vp.height() / vp.width();
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="{} {} {} {}" width="{}" height="{}" data-view="{}">"#,
        num(vp.min[0]),
        num(vp.min[1]),
        num(vp.width()),
        num(vp.height()),
        num(cfg.width_px),
        num(height_px),
        d.view
    );
    let _ = writeln!(
        s,
        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="#ffffff"/>"##,
        num(vp.min[0]),
        num(vp.min[1]),
        num(vp.width()),
        num(vp.height())
    );
    let _ = writeln!(
        s,
        r#"<g fill="none" stroke-linecap="round" stroke-linejoin="round" stroke-width="{}">"#,
        num(line)
    );
    path(&mut s, "table", "#8a8a8a", &d.table);
    for p in &d.pieces {
        let name = escape(&p.name);
        let _ = writeln!(s, r#"<g class="piece" id="piece-{name}" data-piece="{name}">"#);
        path(&mut s, "edges", "#000000", &p.edges);
        path(&mut s, "features", "#a03010", &p.features);
        s.push_str("</g>\n");
    }
    path(&mut s, "gripper", "#2060c0", &d.gripper);
    s.push_str("</g>\n");
    let _ = writeln!(
        s,
        r##"<g class="labels" font-family="DejaVu Sans, Verdana, sans-serif" font-size="{}" text-anchor="middle" fill="#000000" stroke="#ffffff" stroke-width="{}" paint-order="stroke">"##,
        num(font),
        num(font / 6.0)
    );
    for p in &d.pieces {
        if let Some(at) = p.label {
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{}" dy="0.35em">{}</text>"#,
                num(at[0]),
                num(at[1]),
                escape(&p.name)
            );
        }
    }
    s.push_str("</g>\n</svg>\n");
    s
}

/// One `<path>` of strokes, or nothing when there are none.
fn path(s: &mut String, class: &str, colour: &str, strokes: &[Stroke]) {
    if strokes.is_empty() {
        return;
    }
    let _ = write!(s, r#"<path class="{class}" stroke="{colour}" d=""#);
    for (i, st) in strokes.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        match st {
            Stroke::Line(a, b) => {
                let _ = write!(s, "M{} L{}", pt(a), pt(b));
            }
            Stroke::Cubic(a, b, c, e) => {
                let _ = write!(s, "M{} C{} {} {}", pt(a), pt(b), pt(c), pt(e));
            }
        }
    }
    s.push_str("\"/>\n");
}

fn pt(p: &[f64; 2]) -> String {
    format!("{},{}", num(p[0]), num(p[1]))
}

/// A number rounded to 0.01 mm (see [`crate::markup::num`]).
pub(crate) fn num(x: f64) -> String {
    crate::markup::num(x, 2)
}

/// Text escaped for XML content and attributes.
pub(crate) fn escape(s: &str) -> String {
    crate::markup::escape(s, crate::markup::Quotes::Double)
}
