//! Line and point plots on the raster canvas, for the figures of
//! `ejecta analyze`: linear or logarithmic axes with labelled ticks.

use super::canvas::{Canvas, Rgb, BLACK, GREY};
use crate::error::Error;

/// One data series.
pub struct Series<'a> {
    pub label: &'a str,
    pub points: &'a [(f64, f64)],
    pub color: Rgb,
    /// Joined by lines (else drawn as points).
    pub line: bool,
}

pub struct Axes<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub log_x: bool,
    pub log_y: bool,
}

fn ticks(lo: f64, hi: f64, log: bool) -> Vec<f64> {
    if log {
        let (a, b) = (lo.floor() as i32, hi.ceil() as i32);
        let decades: Vec<f64> = (a..=b).map(f64::from).collect();
        let mut t: Vec<f64> = decades.iter().copied().filter(|t| (lo..=hi).contains(t)).collect();
        if t.len() < 3 {
            // Less than three decades: 2 and 5 within each too.
            t = decades
                .iter()
                .flat_map(|d| [*d, d + 2f64.log10(), d + 5f64.log10()])
                .filter(|t| (lo..=hi).contains(t))
                .collect();
        }
        return t;
    }
    let raw = (hi - lo) / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(raw);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

fn tick_label(v: f64, log: bool) -> String {
    if log {
        return format!("{:.0e}", 10f64.powf(v));
    }
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e4 || v.abs() < 1e-2 {
        format!("{v:.1e}")
    } else {
        format!("{}", (v * 1e3).round() / 1e3)
    }
}

/// Draws the series into a `width` × `height` picture.
pub fn plot(series: &[Series], axes: &Axes, width: u32, height: u32) -> Result<Canvas, Error> {
    let tx = |x: f64| if axes.log_x { x.log10() } else { x };
    let ty = |y: f64| if axes.log_y { y.log10() } else { y };
    let pts = || {
        series
            .iter()
            .flat_map(|s| s.points.iter())
            .map(|&(x, y)| (tx(x), ty(y)))
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    };
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (x, y) in pts() {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return Err(Error::invalid(format!("no data to plot for `{}`", axes.title)));
    }
    if x1 <= x0 {
        (x0, x1) = (x0 - 0.5, x1 + 0.5);
    }
    if y1 <= y0 {
        (y0, y1) = (y0 - 0.5, y1 + 0.5);
    }
    let pad = |a: f64, b: f64| 0.04 * (b - a);
    let (px, py) = (pad(x0, x1), pad(y0, y1));
    let (x0, x1, y0, y1) = (x0 - px, x1 + px, y0 - py, y1 + py);
    let mut c = Canvas::new(width, height)?;
    let (left, right, top, bottom) = (78.0, 16.0, 34.0, 52.0);
    let (w, h) = (f64::from(width) - left - right, f64::from(height) - top - bottom);
    let sx = |x: f64| left + (x - x0) / (x1 - x0) * w;
    let sy = |y: f64| top + (y1 - y) / (y1 - y0) * h;
    let tw = c.text_width(axes.title, 16.0);
    c.text((f64::from(width) as f32 - tw) / 2.0, 8.0, axes.title, 16.0, BLACK);
    c.stroke_rect(left as i64, top as i64, (left + w) as i64, (top + h) as i64, BLACK);
    for t in ticks(x0, x1, axes.log_x) {
        let x = sx(t);
        c.fill_rect(x as i64, (top + h) as i64, x as i64 + 1, (top + h) as i64 + 5, BLACK);
        let label = tick_label(t, axes.log_x);
        let lw = c.text_width(&label, 12.0);
        c.text(x as f32 - lw / 2.0, (top + h + 7.0) as f32, &label, 12.0, BLACK);
    }
    for t in ticks(y0, y1, axes.log_y) {
        let y = sy(t);
        c.fill_rect(left as i64 - 5, y as i64, left as i64, y as i64 + 1, BLACK);
        let label = tick_label(t, axes.log_y);
        let lw = c.text_width(&label, 12.0);
        c.text(left as f32 - 8.0 - lw, y as f32 - 7.0, &label, 12.0, BLACK);
    }
    let xw = c.text_width(axes.x_label, 14.0);
    c.text(
        (left + w / 2.0) as f32 - xw / 2.0,
        (f64::from(height) - 22.0) as f32,
        axes.x_label,
        14.0,
        BLACK,
    );
    c.text(4.0, (top - 22.0) as f32, axes.y_label, 13.0, GREY);
    let mut legend_y = top + 8.0;
    for s in series {
        let mut prev: Option<(f64, f64)> = None;
        for &(x, y) in s.points {
            let (x, y) = (tx(x), ty(y));
            if !(x.is_finite() && y.is_finite()) {
                prev = None;
                continue;
            }
            let p = (sx(x), sy(y));
            if s.line {
                if let Some(q) = prev {
                    let steps = ((p.0 - q.0).abs().max((p.1 - q.1).abs()).ceil() as usize).max(1);
                    for k in 0..=steps {
                        let f = k as f64 / steps as f64;
                        c.fill_disc(q.0 + (p.0 - q.0) * f, q.1 + (p.1 - q.1) * f, 1.2, s.color);
                    }
                }
                prev = Some(p);
            } else {
                c.fill_disc(p.0, p.1, 4.0, s.color);
            }
        }
        let lx = left + w - 8.0 - f64::from(c.text_width(s.label, 13.0)) - 20.0;
        c.fill_rect(
            lx as i64,
            legend_y as i64 + 4,
            lx as i64 + 12,
            legend_y as i64 + 14,
            s.color,
        );
        c.text(lx as f32 + 18.0, legend_y as f32, s.label, 13.0, BLACK);
        legend_y += 18.0;
    }
    Ok(c)
}
