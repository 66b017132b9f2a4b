//! PNG pictures of a [`Drawing`], rasterized in Rust: tiny-skia strokes the same paths the SVG
//! holds, and the labels are filled from the glyph outlines of a TrueType font (ttf-parser)
//! that the caller supplies (the renderer does no IO).

use tiny_skia::{Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Transform};

use super::svg::{scales, viewport};
use super::{Drawing, RenderError, Stroke, SvgConfig};

/// The PNG file of a drawing, laid out as [`super::svg`] lays it out; `font` is the bytes of a
/// TrueType font for the labels.
pub fn png(d: &Drawing, cfg: &SvgConfig, font: &[u8]) -> Result<Vec<u8>, RenderError> {
    let face = ttf_parser::Face::parse(font, 0).map_err(|e| RenderError::Font(e.to_string()))?;
    let vp = viewport(d, cfg);
    let (line, font_mm) = scales(&vp);
    let k = cfg.width_px / vp.width();
    let w = cfg.width_px.round().max(1.0) as u32;
    let h = (vp.height() * k).round().max(1.0) as u32;
    let mut pm = Pixmap::new(w, h).ok_or_else(|| RenderError::Raster(format!("no {w} x {h} picture")))?;
    pm.fill(Color::WHITE);
    let to_px = |p: &[f64; 2]| (((p[0] - vp.min[0]) * k) as f32, ((p[1] - vp.min[1]) * k) as f32);
    let width = ((line * k) as f32).max(1.0);
    let mut layer = |strokes: &[Stroke], rgb: (u8, u8, u8)| {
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
            let stroke = tiny_skia::Stroke { width, line_cap: LineCap::Round, line_join: LineJoin::Round, ..Default::default() };
            pm.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
        }
    };
    layer(&d.table, (0x8a, 0x8a, 0x8a));
    for p in &d.pieces {
        layer(&p.edges, (0, 0, 0));
        layer(&p.features, (0xa0, 0x30, 0x10));
    }
    layer(&d.gripper, (0x20, 0x60, 0xc0));
    let size = (font_mm * k) as f32;
    for p in &d.pieces {
        let Some(at) = p.label else { continue };
        let (cx, cy) = to_px(&at);
        if let Some(path) = text_path(&face, &p.name, size, cx, cy + 0.35 * size) {
            let mut halo = Paint::default();
            halo.set_color_rgba8(255, 255, 255, 255);
            halo.anti_alias = true;
            let stroke = tiny_skia::Stroke { width: size / 6.0, line_join: LineJoin::Round, ..Default::default() };
            pm.stroke_path(&path, &halo, &stroke, Transform::identity(), None);
            let mut ink = Paint::default();
            ink.set_color_rgba8(0, 0, 0, 255);
            ink.anti_alias = true;
            pm.fill_path(&path, &ink, FillRule::Winding, Transform::identity(), None);
        }
    }
    pm.encode_png().map_err(|e| RenderError::Raster(e.to_string()))
}

/// The outline of `text` set in `face` at `size` pixels, centred on `cx` with its baseline at `y`.
fn text_path(face: &ttf_parser::Face<'_>, text: &str, size: f32, cx: f32, y: f32) -> Option<tiny_skia::Path> {
    let scale = size / f32::from(face.units_per_em().max(1));
    let glyphs: Vec<_> = text.chars().filter_map(|c| face.glyph_index(c).or_else(|| face.glyph_index('?'))).collect();
    let advance: f32 = glyphs.iter().map(|g| f32::from(face.glyph_hor_advance(*g).unwrap_or(0)) * scale).sum();
    let mut out = Outline { pb: PathBuilder::new(), x: cx - advance / 2.0, y, scale };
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
