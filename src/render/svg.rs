//! SVG text of a [`Drawing`]: byte-stable (coordinates rounded to 0.01 mm, fixed order), one
//! group per piece with its edges and its features as separate paths, labels on top.

use super::{Bounds, Drawing, Stroke};
use crate::markup::{PathStyle, Quotes, Svg};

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
    let box_ = [vp.min[0], vp.min[1], vp.width(), vp.height()];
    let mut w = Svg::new(2, Quotes::Double);
    w.root().nums("viewBox", &box_).num("width", cfg.width_px).num("height", height_px).attr("data-view", &d.view.to_string()).open().nl();
    w.elem("rect").num("x", box_[0]).num("y", box_[1]).num("width", box_[2]).num("height", box_[3]).attr("fill", "#ffffff").end().nl();
    w.elem("g").attrs(&[("fill", "none"), ("stroke-linecap", "round"), ("stroke-linejoin", "round")]).num("stroke-width", line).open().nl();
    path(&mut w, "table", "#8a8a8a", &d.table);
    for p in &d.pieces {
        w.elem("g").attr("class", "piece").attr("id", &format!("piece-{}", p.name)).attr("data-piece", &p.name).open().nl();
        path(&mut w, "edges", "#000000", &p.edges);
        path(&mut w, "features", "#a03010", &p.features);
        w.close().nl();
    }
    path(&mut w, "gripper", "#2060c0", &d.gripper);
    w.close().nl();
    w.elem("g")
        .attrs(&[("class", "labels"), ("font-family", "DejaVu Sans, Verdana, sans-serif")])
        .num("font-size", font)
        .attrs(&[("text-anchor", "middle"), ("fill", "#000000"), ("stroke", "#ffffff")])
        .num("stroke-width", font / 6.0)
        .attr("paint-order", "stroke")
        .open()
        .nl();
    for p in &d.pieces {
        if let Some(at) = p.label {
            w.elem("text").num("x", at[0]).num("y", at[1]).attr("dy", "0.35em").text(&p.name).nl();
        }
    }
    w.finish()
}

/// One `<path>` of strokes, or nothing when there are none.
fn path(w: &mut Svg, class: &str, colour: &str, strokes: &[Stroke]) {
    if strokes.is_empty() {
        return;
    }
    let mut data = w.path_data(PathStyle::Compact);
    for st in strokes {
        match *st {
            Stroke::Line(a, b) => data.move_to(a).line_to(b),
            Stroke::Cubic(a, b, c, e) => data.move_to(a).cubic_to(b, c, e),
        };
    }
    w.elem("path").attr("class", class).attr("stroke", colour).attr("d", data.as_str()).end().nl();
}

/// Text escaped for XML and HTML content and attributes (the storyboard's captions).
pub(crate) fn escape(s: &str) -> String {
    crate::markup::escape(s, crate::markup::Quotes::Double)
}
