//! Particle pictures of snapshots (`ejecta render`): one panel per
//! snapshot, side by side, with a shared colour scale, each labelled with
//! its scheme and time. 2D snapshots show the plane; 3D ones the slab
//! |y − y_mid| < h̄ as an x–z section (at the plane itself where y has a
//! mirror boundary); 1D ones the field against x. A mirror along x (the
//! axis of an axisymmetric run) is drawn with the mirrored half beside the
//! simulated one, as a full section.
//! [`plot`] draws the line plots of `ejecta analyze`.

mod canvas;
pub mod plot;

pub use canvas::Canvas;
use canvas::{Rgb, BLACK, GREY};

use crate::error::Error;
use crate::io::Snapshot;

/// The widest panel `render` draws, in pixels.
pub const MAX_PANEL_WIDTH: u32 = 8192;

/// What colours the particles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorBy {
    Material,
    /// By body (projectile and target of one material apart).
    Body,
    Pressure,
    PeakPressure,
    Density,
    Speed,
}

impl ColorBy {
    pub fn parse(s: &str) -> Result<ColorBy, String> {
        Ok(match s {
            "material" => ColorBy::Material,
            "body" => ColorBy::Body,
            "pressure" => ColorBy::Pressure,
            "peak_pressure" => ColorBy::PeakPressure,
            "density" => ColorBy::Density,
            "speed" => ColorBy::Speed,
            _ => {
                return Err(format!(
                    "`{s}` is not a colouring; use material, body, pressure, peak_pressure, density or speed"
                ))
            }
        })
    }

    fn label(self) -> &'static str {
        match self {
            ColorBy::Material => "material",
            ColorBy::Body => "body",
            ColorBy::Pressure => "pressure (Pa)",
            ColorBy::PeakPressure => "peak pressure (Pa)",
            ColorBy::Density => "density (kg/m³)",
            ColorBy::Speed => "speed (m/s)",
        }
    }

    /// Pressures span decades: shown on a log scale.
    fn logarithmic(self) -> bool {
        matches!(self, ColorBy::Pressure | ColorBy::PeakPressure)
    }
}

/// Distinct colours for materials or bodies (by `MaterialID` or `BodyID`)
/// and for the series of plots.
const PALETTE: [Rgb; 8] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
];

pub fn material_color(id: u32) -> Rgb {
    PALETTE[id as usize % PALETTE.len()]
}

/// A perceptually ordered map (viridis, five stops, linear between them).
fn colormap(t: f64) -> Rgb {
    const STOPS: [Rgb; 5] = [
        [68, 1, 84],
        [59, 82, 139],
        [33, 145, 140],
        [94, 201, 98],
        [253, 231, 37],
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - k as f64;
    std::array::from_fn(|c| (f64::from(STOPS[k][c]) * (1.0 - f) + f64::from(STOPS[k + 1][c]) * f).round() as u8)
}

/// The particles a panel shows: plane coordinates and the colour value.
struct Points {
    xy: Vec<(f64, f64)>,
    value: Vec<f64>,
    material: Vec<u32>,
    /// Drawing radius in data units.
    radius: f64,
}

fn field<'a>(s: &'a Snapshot, name: &str) -> Result<&'a [f64], Error> {
    s.f64_field(name).map(|(d, _)| d).ok_or_else(|| {
        Error::invalid(format!(
            "the snapshot has no {name} field (check `output {{ fields [...] }}`)"
        ))
    })
}

fn points(s: &Snapshot, by: ColorBy) -> Result<Points, Error> {
    let x = field(s, "Coordinates")?;
    let h = field(s, "SmoothingLength")?;
    // Colour classes: materials, or bodies.
    let id_field = if by == ColorBy::Body { "BodyID" } else { "MaterialID" };
    let material = s
        .u32_field(id_field)
        .ok_or_else(|| Error::invalid(format!("the snapshot has no {id_field} field")))?;
    let n = h.len();
    let value: Vec<f64> = match by {
        ColorBy::Material | ColorBy::Body => material.iter().map(|&m| f64::from(m)).collect(),
        ColorBy::Pressure => field(s, "Pressure")?.to_vec(),
        ColorBy::PeakPressure => field(s, "PeakPressure")?.to_vec(),
        ColorBy::Density => field(s, "Density")?.to_vec(),
        ColorBy::Speed => {
            let v = field(s, "Velocities")?;
            (0..n)
                .map(|i| (v[3 * i].powi(2) + v[3 * i + 1].powi(2) + v[3 * i + 2].powi(2)).sqrt())
                .collect()
        }
    };
    let mean_h = h.iter().sum::<f64>() / n.max(1) as f64;
    let dim = s.header.dimension;
    // Mirror planes of the run: a section through a symmetry plane, and the
    // mirrored half drawn beside the simulated one (the axis of an
    // axisymmetric run included).
    let config = crate::config::Config::from_ron(&s.resolved_config).ok();
    let mirror = |axis: usize| {
        config
            .as_ref()
            .filter(|c| axis < c.dimensions)
            .and_then(|c| c.domain.mirror_plane(axis))
    };
    let keep: Vec<usize> = match (dim, mirror(1)) {
        (3, Some(plane)) => (0..n).filter(|&i| x[3 * i + 1] - plane < mean_h).collect(),
        (3, None) => {
            let (lo, hi) = (0..n).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), i| {
                (a.min(x[3 * i + 1]), b.max(x[3 * i + 1]))
            });
            let mid = 0.5 * (lo + hi);
            (0..n).filter(|&i| (x[3 * i + 1] - mid).abs() < mean_h).collect()
        }
        _ => (0..n).collect(),
    };
    // A 1D panel is a profile: of the coloured field, or of the density
    // when the colour is a class (material, body).
    let profile = match by {
        ColorBy::Material | ColorBy::Body if dim == 1 => field(s, "Density")?,
        _ => &value[..],
    };
    let mut xy: Vec<(f64, f64)> = keep
        .iter()
        .map(|&i| match dim {
            1 => (x[3 * i], profile[i]),
            2 => (x[3 * i], x[3 * i + 1]),
            _ => (x[3 * i], x[3 * i + 2]),
        })
        .collect();
    let mut keep = keep;
    if let (true, Some(plane)) = (dim > 1, mirror(0)) {
        let images: Vec<(f64, f64)> = xy.iter().map(|&(a, b)| (2.0 * plane - a, b)).collect();
        xy.extend(images);
        keep.extend_from_within(..);
    }
    // A particle's share of the plane is about (h/η)²; draw it a little larger.
    let radius = if dim == 1 { 0.0 } else { 0.45 * mean_h };
    Ok(Points {
        xy,
        value: keep.iter().map(|&i| value[i]).collect(),
        material: keep.iter().map(|&i| material[i]).collect(),
        radius,
    })
}

/// Renders `snapshots` side by side, `panel` pixels wide each.
pub fn render(snapshots: &[Snapshot], by: ColorBy, panel: u32) -> Result<Canvas, Error> {
    if snapshots.is_empty() {
        return Err(Error::invalid("no snapshot to render"));
    }
    if panel > MAX_PANEL_WIDTH {
        return Err(Error::Usage(format!(
            "--width {panel} is wider than the limit of {MAX_PANEL_WIDTH} pixels"
        )));
    }
    let sets: Vec<Points> = snapshots.iter().map(|s| points(s, by)).collect::<Result<_, _>>()?;
    // Shared bounds and colour scale over all panels.
    let mut b = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    let (mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let log = by.logarithmic();
    for p in &sets {
        for (&(x, y), &v) in p.xy.iter().zip(&p.value) {
            b = (
                b.0.min(x - p.radius),
                b.1.max(x + p.radius),
                b.2.min(y - p.radius),
                b.3.max(y + p.radius),
            );
            let v = if log { v.max(1.0).log10() } else { v };
            if v.is_finite() {
                vmin = vmin.min(v);
                vmax = vmax.max(v);
            }
        }
    }
    if !(b.0.is_finite() && b.2.is_finite() && b.1.is_finite() && b.3.is_finite()) {
        return Err(Error::invalid("the snapshots hold no particles to draw"));
    }
    // A uniform profile or a single particle still gets a frame around it.
    let pad = |lo: f64, hi: f64| {
        let half = 0.5 * lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE);
        if lo < hi {
            (lo, hi)
        } else {
            (lo - half, hi + half)
        }
    };
    let ((x_lo, x_hi), (y_lo, y_hi)) = (pad(b.0, b.1), pad(b.2, b.3));
    let b = (x_lo, x_hi, y_lo, y_hi);
    let (span_x, span_y) = (b.1 - b.0, b.3 - b.2);
    let plot_w = panel.max(100) - 20;
    let one_d = snapshots[0].header.dimension == 1;
    let plot_h = if one_d {
        plot_w / 2
    } else {
        ((f64::from(plot_w) * span_y / span_x).round() as u32).clamp(60, 3 * plot_w)
    };
    let (top, legend) = (34u32, 60u32);
    let width = panel.max(100) * snapshots.len() as u32;
    let height = top + plot_h + legend;
    let mut c = Canvas::new(width, height)?;
    // Equal scales on both axes, except for a 1D profile.
    let (mut sx, mut sy) = (f64::from(plot_w) / span_x, f64::from(plot_h) / span_y);
    if !one_d {
        sx = sx.min(sy);
        sy = sx;
    }
    for (k, (p, s)) in sets.iter().zip(snapshots).enumerate() {
        let x0 = (k as u32 * panel.max(100) + 10) as f64;
        let y0 = f64::from(top);
        let title = format!("{}  t = {:.4e} s", s.header.scheme.to_uppercase(), s.header.time);
        let tw = c.text_width(&title, 16.0);
        c.text(
            (x0 + (f64::from(plot_w) - f64::from(tw)) / 2.0) as f32,
            8.0,
            &title,
            16.0,
            BLACK,
        );
        c.stroke_rect(
            x0 as i64 - 1,
            y0 as i64 - 1,
            (x0 + f64::from(plot_w)) as i64 + 1,
            (y0 + f64::from(plot_h)) as i64 + 1,
            GREY,
        );
        let r_px = p.radius * sx;
        for i in 0..p.xy.len() {
            let (x, y) = p.xy[i];
            let color = match by {
                ColorBy::Material | ColorBy::Body => material_color(p.material[i]),
                _ => {
                    let v = if log { p.value[i].max(1.0).log10() } else { p.value[i] };
                    colormap((v - vmin) / (vmax - vmin).max(f64::MIN_POSITIVE))
                }
            };
            let (px, py) = (x0 + (x - b.0) * sx, y0 + (b.3 - y) * sy);
            c.fill_disc(px, py, r_px.max(if one_d { 1.5 } else { 0.5 }), color);
        }
    }
    legend_bar(&mut c, snapshots, by, (vmin, vmax), top + plot_h + 12);
    Ok(c)
}

fn legend_bar(c: &mut Canvas, snapshots: &[Snapshot], by: ColorBy, (vmin, vmax): (f64, f64), y: u32) {
    let y = y as f32;
    if matches!(by, ColorBy::Material | ColorBy::Body) {
        let names: Vec<String> = if by == ColorBy::Body {
            crate::config::Config::from_ron(&snapshots[0].resolved_config)
                .map(|c| c.bodies.iter().map(|b| b.name.clone()).collect())
                .unwrap_or_default()
        } else {
            snapshots[0].material_names.clone()
        };
        let mut x = 12.0f32;
        for (id, name) in names.iter().enumerate() {
            c.fill_rect(
                x as i64,
                y as i64 + 3,
                x as i64 + 14,
                y as i64 + 17,
                material_color(id as u32),
            );
            c.text(x + 20.0, y, name, 15.0, BLACK);
            x += 40.0 + c.text_width(name, 15.0);
        }
        return;
    }
    let (x0, x1) = (12i64, (c.width as i64 - 12).min(412));
    for x in x0..x1 {
        let t = (x - x0) as f64 / (x1 - x0 - 1).max(1) as f64;
        c.fill_rect(x, y as i64 + 2, x + 1, y as i64 + 18, colormap(t));
    }
    let fmt = |v: f64| {
        if by.logarithmic() {
            format!("{:.2e}", 10f64.powf(v))
        } else {
            format!("{v:.3e}")
        }
    };
    let label = format!(
        "{}: {} … {}{}",
        by.label(),
        fmt(vmin),
        fmt(vmax),
        if by.logarithmic() { " (log)" } else { "" }
    );
    c.text(x0 as f32, y + 22.0, &label, 14.0, BLACK);
}
