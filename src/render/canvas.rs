//! An RGB raster with the few primitives particle pictures need: filled
//! rectangles and discs, anti-aliased text (ab_glyph, a TrueType font from
//! the system), and PNG output.

use crate::error::Error;
use ab_glyph::{Font, FontVec, PxScale, ScaleFont};
use std::path::Path;

/// The largest picture drawn: 100 million pixels, 300 MB of RGB.
pub const MAX_PIXELS: u64 = 100_000_000;

pub type Rgb = [u8; 3];

pub const BLACK: Rgb = [0, 0, 0];
pub const GREY: Rgb = [150, 150, 150];

pub struct Canvas {
    pub width: u32,
    pub height: u32,
    pixels: Vec<u8>,
    font: FontVec,
}

/// Fonts tried for labels, after `$EJECTA_FONT`.
const FONTS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/Library/Fonts/Arial.ttf",
];

fn load_font() -> Result<FontVec, Error> {
    let env = std::env::var("EJECTA_FONT").ok();
    let candidates: Vec<&str> = env.iter().map(String::as_str).chain(FONTS.iter().copied()).collect();
    for path in &candidates {
        if let Ok(bytes) = std::fs::read(path) {
            return FontVec::try_from_vec(bytes).map_err(|e| Error::io("read the font", Path::new(path), e));
        }
    }
    Err(Error::Failed(format!(
        "no TrueType font for the labels (looked for {}); install fonts-dejavu-core or set EJECTA_FONT to a .ttf file",
        candidates.join(", ")
    )))
}

impl Canvas {
    pub fn new(width: u32, height: u32) -> Result<Canvas, Error> {
        let pixels = u64::from(width) * u64::from(height);
        if pixels > MAX_PIXELS {
            return Err(Error::invalid(format!(
                "a {width} × {height} picture has {pixels} pixels, more than the limit of {MAX_PIXELS}; \
                 draw fewer snapshots at once or a smaller --width"
            )));
        }
        Ok(Canvas {
            width,
            height,
            pixels: vec![255; width as usize * height as usize * 3],
            font: load_font()?,
        })
    }

    fn blend(&mut self, x: i64, y: i64, color: Rgb, alpha: f32) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return;
        }
        let k = (y as usize * self.width as usize + x as usize) * 3;
        for c in 0..3 {
            let old = f32::from(self.pixels[k + c]);
            self.pixels[k + c] = (old + (f32::from(color[c]) - old) * alpha).round() as u8;
        }
    }

    pub fn pixel(&self, x: u32, y: u32) -> Rgb {
        let k = (y as usize * self.width as usize + x as usize) * 3;
        [self.pixels[k], self.pixels[k + 1], self.pixels[k + 2]]
    }

    pub fn fill_rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, color: Rgb) {
        for y in y0.max(0)..y1.min(self.height as i64) {
            for x in x0.max(0)..x1.min(self.width as i64) {
                self.blend(x, y, color, 1.0);
            }
        }
    }

    pub fn stroke_rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, color: Rgb) {
        self.fill_rect(x0, y0, x1, y0 + 1, color);
        self.fill_rect(x0, y1 - 1, x1, y1, color);
        self.fill_rect(x0, y0, x0 + 1, y1, color);
        self.fill_rect(x1 - 1, y0, x1, y1, color);
    }

    /// A disc of radius `r` pixels centred at (cx, cy).
    pub fn fill_disc(&mut self, cx: f64, cy: f64, r: f64, color: Rgb) {
        if r < 0.75 {
            self.blend(cx.floor() as i64, cy.floor() as i64, color, 1.0);
            return;
        }
        let (x0, x1) = ((cx - r).floor() as i64, (cx + r).ceil() as i64);
        let (y0, y1) = ((cy - r).floor() as i64, (cy + r).ceil() as i64);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
                if dx * dx + dy * dy <= r * r {
                    self.blend(x, y, color, 1.0);
                }
            }
        }
    }

    /// Width in pixels of `text` at `size`.
    pub fn text_width(&self, text: &str, size: f32) -> f32 {
        let scaled = self.font.as_scaled(PxScale::from(size));
        text.chars().map(|c| scaled.h_advance(scaled.glyph_id(c))).sum()
    }

    /// Draws `text` with its top-left corner at (x, y).
    pub fn text(&mut self, x: f32, y: f32, text: &str, size: f32, color: Rgb) {
        let scale = PxScale::from(size);
        let (ascent, advances, glyphs): (f32, Vec<f32>, Vec<_>) = {
            let scaled = self.font.as_scaled(scale);
            let ids: Vec<_> = text.chars().map(|c| scaled.glyph_id(c)).collect();
            (
                scaled.ascent(),
                ids.iter().map(|&id| scaled.h_advance(id)).collect(),
                ids,
            )
        };
        let mut pen = x;
        for (id, advance) in glyphs.into_iter().zip(advances) {
            let glyph = id.with_scale_and_position(scale, ab_glyph::point(pen, y + ascent));
            if let Some(outline) = self.font.outline_glyph(glyph) {
                let b = outline.px_bounds();
                let mut cover = Vec::new();
                outline.draw(|gx, gy, c| cover.push((gx, gy, c)));
                for (gx, gy, c) in cover {
                    self.blend(
                        b.min.x as i64 + gx as i64,
                        b.min.y as i64 + gy as i64,
                        color,
                        c.min(1.0),
                    );
                }
            }
            pen += advance;
        }
    }

    pub fn save_png(&self, path: &Path) -> Result<(), Error> {
        let fail = |e: &dyn std::fmt::Display| Error::io("write", path, e);
        let mut bytes = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut bytes, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().map_err(|e| fail(&e))?;
            w.write_image_data(&self.pixels).map_err(|e| fail(&e))?;
        }
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| fail(&e))?;
        }
        std::fs::write(path, bytes).map_err(|e| fail(&e))
    }
}
