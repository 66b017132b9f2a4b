//! SVG text of a [`Drawing`]: byte-stable (coordinates rounded to 0.01 mm, fixed order), one
//! group per piece with its edges and its features as separate paths (the held piece orange,
//! the pieces the command moved with a heavier line, `data-moved`); the labels in a column
//! off the geometry with leader lines, a scale bar and an axis triad (see [`layout`]).

use super::{Bounds, Drawing, Point2, Stroke};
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

/// One piece's name, set off the geometry in a column to the right, with a leader line to
/// a visible point of the piece.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Label {
    pub name: String,
    /// The visible point of the piece the leader line ends at.
    pub anchor: Point2,
    /// The text's left end, on its middle line.
    pub at: Point2,
    /// The text's box (estimated from its length; a glyph is at most 0.7 em wide).
    pub rect: Bounds,
}

/// Where everything of a picture goes, in drawing millimetres.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Layout {
    pub vp: Bounds,
    pub line: f64,
    pub font: f64,
    pub labels: Vec<Label>,
    /// The scale bar: its left end, its length in mm (drawing units are world mm).
    pub bar: (Point2, f64),
    /// The axis triad: its origin and the drawn tip of x, y and z (none for an axis seen end-on).
    pub triad: (Point2, Vec<(&'static str, Point2)>),
}

/// Lay out `d` under `cfg`: the framed region (`cfg.frame`, else what `cfg.fit` frames), the
/// labels in a column right of it (in the order of their pieces' heights, a line apart, so
/// they overlap neither each other nor anything framed), and below it a scale bar and an axis
/// triad.
pub(crate) fn layout(d: &Drawing, cfg: &SvgConfig) -> Layout {
    let mut b = cfg.frame.unwrap_or_else(|| d.framed(cfg.fit));
    if b.is_empty() {
        b = Bounds { min: [0.0, 0.0], max: [100.0, 100.0] };
    }
    let size = b.width().max(b.height()).max(1.0);
    let font = size / 28.0;
    let line = size / 600.0;
    let mut all = b;
    // labels: a column right of the frame, in the order of their anchors' heights
    let mut named: Vec<(&str, Point2)> = d.pieces.iter().filter_map(|p| p.label.map(|a| (p.name.as_str(), a))).collect();
    named.sort_by(|x, y| x.1[1].total_cmp(&y.1[1]).then(x.0.cmp(y.0)));
    let x0 = b.max[0] + 0.08 * size;
    let pitch = 1.5 * font;
    let mut y = b.min[1] + 0.5 * font;
    let mut labels = Vec::new();
    for (name, anchor) in named {
        y = y.max(anchor[1]);
        let w = 0.7 * font * name.chars().count().max(1) as f64;
        let rect = Bounds { min: [x0, y - 0.6 * font], max: [x0 + w, y + 0.6 * font] };
        all = all.union(&rect);
        labels.push(Label { name: name.to_string(), anchor, at: [x0, y], rect });
        y += pitch;
    }
    // scale bar and triad in a band below the frame
    let band = b.max[1] + 0.12 * size;
    let bar_len = nice_length(size / 4.0);
    let bar = ([b.min[0], band], bar_len);
    all.add([b.min[0], band + 1.2 * font]);
    all.add([b.min[0] + bar_len, band - 1.2 * font]);
    let cam = super::camera::Camera::new(d.view);
    let origin = [b.min[0] + bar_len + 0.12 * size, band];
    let arm = 0.08 * size;
    let mut tips = Vec::new();
    for (name, axis) in [("x", nalgebra::Point3::new(1.0, 0.0, 0.0)), ("y", nalgebra::Point3::new(0.0, 1.0, 0.0)), ("z", nalgebra::Point3::new(0.0, 0.0, 1.0))] {
        let p = cam.project(&axis);
        let len = (p[0] * p[0] + p[1] * p[1]).sqrt();
        if len > 0.2 {
            let tip = [origin[0] + arm * p[0], origin[1] + arm * p[1]];
            all.add([tip[0] + 1.2 * font * p[0].signum(), tip[1] + 1.2 * font * p[1].signum()]);
            all.add([tip[0] - 0.6 * font, tip[1] - 0.6 * font]);
            tips.push((name, tip));
        }
    }
    all.add([origin[0] + font, origin[1] + font]);
    let m = 0.04 * size;
    let vp = Bounds { min: [all.min[0] - m, all.min[1] - m], max: [all.max[0] + m, all.max[1] + m] };
    Layout { vp, line, font, labels, bar, triad: (origin, tips) }
}

/// The largest of 1, 2 and 5 times a power of ten that is at most `x` (mm).
fn nice_length(x: f64) -> f64 {
    let p = 10f64.powf(x.max(1e-3).log10().floor());
    [5.0, 2.0, 1.0].into_iter().map(|k| k * p).find(|l| *l <= x).unwrap_or(p)
}

/// How much heavier the line of a piece the command moved is.
pub(crate) const MOVED: f64 = 2.2;

/// The colour of a piece's edges: orange when held, green when the command moved it without
/// holding it (pushed, or fallen), black otherwise.
fn piece_colour(p: &super::PieceDrawing) -> &'static str {
    match (p.held, p.moved) {
        (true, _) => "#c05000",
        (false, true) => "#1a7f37",
        _ => "#000000",
    }
}

/// The SVG document of a drawing.
pub fn svg(d: &Drawing, cfg: &SvgConfig) -> String {
    let lay = layout(d, cfg);
    let (vp, line, font) = (lay.vp, lay.line, lay.font);
    let height_px = cfg.width_px * vp.height() / vp.width();
    let box_ = [vp.min[0], vp.min[1], vp.width(), vp.height()];
    let mut w = Svg::new(2, Quotes::Double);
    w.root().nums("viewBox", &box_).num("width", cfg.width_px).num("height", height_px).attr("data-view", &d.view.to_string()).open().nl();
    w.elem("rect").num("x", box_[0]).num("y", box_[1]).num("width", box_[2]).num("height", box_[3]).attr("fill", "#ffffff").end().nl();
    w.elem("g").attrs(&[("fill", "none"), ("stroke-linecap", "round"), ("stroke-linejoin", "round")]).num("stroke-width", line).open().nl();
    path(&mut w, "table", "#8a8a8a", &d.table);
    for p in &d.pieces {
        let g = w.elem("g").attr("class", "piece").attr("id", &format!("piece-{}", p.name)).attr("data-piece", &p.name);
        // the piece the command moved: a heavier line
        if p.moved { g.attr("data-moved", "true").num("stroke-width", MOVED * line) } else { g }.open().nl();
        path(&mut w, "edges", piece_colour(p), &p.edges);
        path(&mut w, "features", "#a03010", &p.features);
        w.close().nl();
    }
    path(&mut w, "gripper", "#2060c0", &d.gripper);
    w.close().nl();
    // leader lines, then the labels off the geometry
    w.elem("g").attrs(&[("class", "leaders"), ("fill", "none"), ("stroke", "#606060")]).num("stroke-width", line * 0.8).open().nl();
    let leaders: Vec<Stroke> = lay.labels.iter().map(|l| Stroke::Line(l.anchor, [l.at[0] - 0.3 * font, l.at[1]])).collect();
    path(&mut w, "leader", "#606060", &leaders);
    w.close().nl();
    let family = ("font-family", "DejaVu Sans, Verdana, sans-serif");
    w.elem("g").attrs(&[("class", "labels"), family]).num("font-size", font).attrs(&[("text-anchor", "start"), ("fill", "#000000")]).open().nl();
    for l in &lay.labels {
        w.elem("text").num("x", l.at[0]).num("y", l.at[1]).attr("dy", "0.35em").nums("data-box", &[l.rect.min[0], l.rect.min[1], l.rect.max[0], l.rect.max[1]]).text(&l.name).nl();
    }
    w.close().nl();
    // the scale bar and the axis triad
    let ([bx, by], len) = lay.bar;
    let tick = 0.3 * font;
    w.elem("g").attrs(&[("class", "scale"), ("fill", "none")]).num("stroke-width", line * 1.5).open().nl();
    let bar = [Stroke::Line([bx, by], [bx + len, by]), Stroke::Line([bx, by - tick], [bx, by + tick]), Stroke::Line([bx + len, by - tick], [bx + len, by + tick])];
    path(&mut w, "bar", "#000000", &bar);
    w.elem("text").attrs(&[("class", "scale-label"), family]).num("x", bx + len / 2.0).num("y", by - 0.6 * font).num("font-size", font * 0.8).attrs(&[("text-anchor", "middle"), ("stroke", "none"), ("fill", "#000000")]).text(&format!("{} mm", crate::markup::num(len, 3))).nl();
    w.close().nl();
    let (o, tips) = &lay.triad;
    w.elem("g").attrs(&[("class", "triad"), ("fill", "none")]).num("stroke-width", line * 1.5).open().nl();
    let axes: Vec<Stroke> = tips.iter().map(|(_, t)| Stroke::Line(*o, *t)).collect();
    path(&mut w, "axes", "#404040", &axes);
    for (name, t) in tips {
        let (dx, dy) = (t[0] - o[0], t[1] - o[1]);
        let n = (dx * dx + dy * dy).sqrt().max(1e-9);
        w.elem("text")
            .attrs(&[("class", "axis"), family])
            .num("x", t[0] + 0.8 * font * dx / n)
            .num("y", t[1] + 0.8 * font * dy / n)
            .attr("dy", "0.35em")
            .num("font-size", font * 0.8)
            .attrs(&[("text-anchor", "middle"), ("stroke", "none"), ("fill", "#404040")])
            .text(name)
            .nl();
    }
    w.close().nl();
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
