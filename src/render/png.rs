//! PNG pictures of a [`Drawing`], rasterized in Rust: tiny-skia strokes the same paths the SVG
//! holds, and the labels are filled from the glyph outlines of a TrueType font (ttf-parser)
//! that the caller supplies (the renderer does no IO).

use tiny_skia::{Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Transform};

use super::svg::layout;
use super::{Drawing, RenderError, Stroke, SvgConfig};

/// The PNG file of a drawing, laid out as [`super::svg`] lays it out; `font` is the bytes of a
/// TrueType font for the labels.
pub fn png(d: &Drawing, cfg: &SvgConfig, font: &[u8]) -> Result<Vec<u8>, RenderError> {
    let face = ttf_parser::Face::parse(font, 0).map_err(|e| RenderError::Font(e.to_string()))?;
    let lay = layout(d, cfg);
    let (vp, line, font_mm) = (lay.vp, lay.line, lay.font);
    let k = cfg.width_px / vp.width();
    let w = cfg.width_px.round().max(1.0) as u32;
    let h = (vp.height() * k).round().max(1.0) as u32;
    let mut pm = Pixmap::new(w, h).ok_or_else(|| RenderError::Raster(format!("no {w} x {h} picture")))?;
    pm.fill(Color::WHITE);
    let to_px = |p: &[f64; 2]| (((p[0] - vp.min[0]) * k) as f32, ((p[1] - vp.min[1]) * k) as f32);
    let width = ((line * k) as f32).max(1.0);
    let mut layer = |strokes: &[Stroke], rgb: (u8, u8, u8), wide: f32| {
        let mut pb = PathBuilder::new();
        for s in strokes {
            let (x, y) = to_px(&s.start());
            pb.move_to(x, y);
            match s {
                Stroke::Line(_, b) => {
                    let (x, y) = to_px(b);
                    pb.line_to(x, y);
                }
                Stroke::Cubic(_, b, c, e) => {
                    let (x1, y1) = to_px(b);
                    let (x2, y2) = to_px(c);
                    let (x, y) = to_px(e);
                    pb.cubic_to(x1, y1, x2, y2, x, y);
                }
            }
        }
        if let Some(path) = pb.finish() {
            let mut paint = Paint::default();
            paint.set_color_rgba8(rgb.0, rgb.1, rgb.2, 255);
            paint.anti_alias = true;
            let stroke = tiny_skia::Stroke { width: width * wide, line_cap: LineCap::Round, line_join: LineJoin::Round, ..Default::default() };
            pm.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
        }
    };
    layer(&d.table, (0x8a, 0x8a, 0x8a), 1.0);
    for p in &d.pieces {
        let rgb = match (p.held, p.moved) {
            (true, _) => (0xc0, 0x50, 0x00),
            (false, true) => (0x1a, 0x7f, 0x37),
            _ => (0, 0, 0),
        };
        layer(&p.edges, rgb, if p.moved { super::svg::MOVED as f32 } else { 1.0 });
        layer(&p.features, (0xa0, 0x30, 0x10), 1.0);
    }
    layer(&d.gripper, (0x20, 0x60, 0xc0), 1.0);
    // leader lines, the scale bar and the triad, as the SVG has them
    let leaders: Vec<Stroke> = lay.labels.iter().map(|l| Stroke::Line(l.anchor, [l.at[0] - 0.3 * font_mm, l.at[1]])).collect();
    layer(&leaders, (0x60, 0x60, 0x60), 1.0);
    let ([bx, by], len) = lay.bar;
    let tick = 0.3 * font_mm;
    layer(
        &[Stroke::Line([bx, by], [bx + len, by]), Stroke::Line([bx, by - tick], [bx, by + tick]), Stroke::Line([bx + len, by - tick], [bx + len, by + tick])],
        (0, 0, 0),
        1.0,
    );
    let (o, tips) = &lay.triad;
    let axes: Vec<Stroke> = tips.iter().map(|(_, t)| Stroke::Line(*o, *t)).collect();
    layer(&axes, (0x40, 0x40, 0x40), 1.0);
    let size = (font_mm * k) as f32;
    let mut texts: Vec<(String, f32, f32, f32, bool)> = Vec::new();
    for l in &lay.labels {
        let (x, y) = to_px(&l.at);
        texts.push((l.name.clone(), x, y, size, false));
    }
    let (sx, sy) = to_px(&[bx + len / 2.0, by - 0.6 * font_mm]);
    texts.push((format!("{} mm", crate::markup::num(len, 3)), sx, sy - 0.35 * size * 0.8, size * 0.8, true));
    for (name, t) in tips {
        let dx = t[0] - o[0];
        let dy = t[1] - o[1];
        let n = (dx * dx + dy * dy).sqrt().max(1e-9);
        let (x, y) = to_px(&[t[0] + 0.8 * font_mm * dx / n, t[1] + 0.8 * font_mm * dy / n]);
        texts.push((name.to_string(), x, y, size * 0.8, true));
    }
    for (text, x, y, size, centred) in texts {
        if let Some(path) = text_path(&face, &text, size, x, y + 0.35 * size, centred) {
            let mut ink = Paint::default();
            ink.set_color_rgba8(0, 0, 0, 255);
            ink.anti_alias = true;
            pm.fill_path(&path, &ink, FillRule::Winding, Transform::identity(), None);
        }
    }
    pm.encode_png().map_err(|e| RenderError::Raster(e.to_string()))
}

/// The outline of `text` set in `face` at `size` pixels, starting at `x` (centred on it when
/// `centred`) with its baseline at `y`.
fn text_path(face: &ttf_parser::Face<'_>, text: &str, size: f32, x: f32, y: f32, centred: bool) -> Option<tiny_skia::Path> {
    let scale = size / f32::from(face.units_per_em().max(1));
    let glyphs: Vec<_> = text.chars().filter_map(|c| face.glyph_index(c).or_else(|| face.glyph_index('?'))).collect();
    let advance: f32 = glyphs.iter().map(|g| f32::from(face.glyph_hor_advance(*g).unwrap_or(0)) * scale).sum();
    let mut out = Outline { pb: PathBuilder::new(), x: if centred { x - advance / 2.0 } else { x }, y, scale };
    for g in glyphs {
        face.outline_glyph(g, &mut out);
        out.x += f32::from(face.glyph_hor_advance(g).unwrap_or(0)) * scale;
    }
    out.pb.finish()
}

/// Glyph outlines (font units, y up) into a pixel path (y down).
struct Outline {
    pb: PathBuilder,
    x: f32,
    y: f32,
    scale: f32,
}

impl Outline {
    fn p(&self, x: f32, y: f32) -> (f32, f32) {
        (self.x + x * self.scale, self.y - y * self.scale)
    }
}

impl ttf_parser::OutlineBuilder for Outline {
    fn move_to(&mut self, x: f32, y: f32) {
        let (x, y) = self.p(x, y);
        self.pb.move_to(x, y);
    }
    fn line_to(&mut self, x: f32, y: f32) {
        let (x, y) = self.p(x, y);
        self.pb.line_to(x, y);
    }
    fn quad_to(&mut self, x1: f32, y1: f32, x: f32, y: f32) {
        let (x1, y1) = self.p(x1, y1);
        let (x, y) = self.p(x, y);
        self.pb.quad_to(x1, y1, x, y);
    }
    fn curve_to(&mut self, x1: f32, y1: f32, x2: f32, y2: f32, x: f32, y: f32) {
        let (x1, y1) = self.p(x1, y1);
        let (x2, y2) = self.p(x2, y2);
        let (x, y) = self.p(x, y);
        self.pb.cubic_to(x1, y1, x2, y2, x, y);
    }
    fn close(&mut self) {
        self.pb.close();
    }
}
