//! A small CPU rasteriser for `rgb_array` frames: the side view (x–z plane) of the spine,
//! the reference paths of the vertebra centres, the current targets, and the cables coloured
//! by tension (blue slack to red at [`TENSION_SCALE`]); over it, in the 8×8 bitmap font of
//! `font8x8`, the simulated time and the top vertebra's position error (top left) and the
//! tension colour scale with its end values (top right); optionally a zoomed inset of the top
//! vertebra and its target (top right, under the legend), where a 1 mm error is several pixels.
//!
//! Everything is integer placement and plain f64 arithmetic on the state, so a frame is a
//! pure function of the task's state and the options: the same state gives the same bytes.

use font8x8::legacy::BASIC_LEGACY;

use crate::bend::BendTask;

/// Tension drawn fully red, N.
pub const TENSION_SCALE: f64 = 50.0;

/// Width of the world window of the inset, m: 24 mm across, so a 1 mm error is 1/24 of the
/// inset (5 px at the default 480 px frame).
const INSET_WINDOW: f64 = 0.024;

/// Length of the inset's scale bar, m.
const INSET_BAR: f64 = 0.005;

/// What a frame shows beyond the side view, the time, the error and the legend.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameOptions {
    /// Draw the zoomed inset of the top vertebra (top right, under the legend).
    pub inset: bool,
}

type Rgb = [u8; 3];
const WHITE: Rgb = [255, 255, 255];
const TEXT: Rgb = [20, 20, 20];
const BORDER: Rgb = [120, 120, 120];
const TARGET: Rgb = [0, 170, 0];
const REFERENCE_PATH: Rgb = [150, 200, 150];
const NODE: Rgb = [230, 140, 0];

struct Canvas {
    w: usize,
    h: usize,
    px: Vec<u8>,
}

impl Canvas {
    fn new(w: usize, h: usize) -> Self {
        Self {
            w,
            h,
            px: vec![255; w * h * 3],
        }
    }

    fn put(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            let i = 3 * (y as usize * self.w + x as usize);
            self.px[i..i + 3].copy_from_slice(&c);
        }
    }

    fn disc(&mut self, cx: f64, cy: f64, r: f64, c: Rgb) {
        let (x0, x1) = ((cx - r).floor() as i64, (cx + r).ceil() as i64);
        let (y0, y1) = ((cy - r).floor() as i64, (cy + r).ceil() as i64);
        for y in y0.max(0)..=y1.min(self.h as i64 - 1) {
            for x in x0.max(0)..=x1.min(self.w as i64 - 1) {
                let (dx, dy) = (x as f64 - cx, y as f64 - cy);
                if dx * dx + dy * dy <= r * r {
                    self.put(x, y, c);
                }
            }
        }
    }

    /// A line of half-width `r` (pixels) from a to b.
    fn line(&mut self, a: (f64, f64), b: (f64, f64), r: f64, c: Rgb) {
        let (x0, x1) = ((a.0.min(b.0) - r).floor() as i64, (a.0.max(b.0) + r).ceil() as i64);
        let (y0, y1) = ((a.1.min(b.1) - r).floor() as i64, (a.1.max(b.1) + r).ceil() as i64);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        for y in y0.max(0)..=y1.min(self.h as i64 - 1) {
            for x in x0.max(0)..=x1.min(self.w as i64 - 1) {
                let (px, py) = (x as f64 - a.0, y as f64 - a.1);
                let t = if len2 > 0.0 {
                    ((px * dx + py * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (ex, ey) = (px - t * dx, py - t * dy);
                if ex * ex + ey * ey <= r * r {
                    self.put(x, y, c);
                }
            }
        }
    }

    /// A filled axis-aligned rectangle, `w × h` pixels from its top-left corner.
    fn rect(&mut self, x: i64, y: i64, w: i64, h: i64, c: Rgb) {
        for yy in y.max(0)..(y + h).min(self.h as i64) {
            for xx in x.max(0)..(x + w).min(self.w as i64) {
                self.put(xx, yy, c);
            }
        }
    }

    /// A one-pixel outline of the rectangle `w × h` from (x, y).
    fn outline(&mut self, x: i64, y: i64, w: i64, h: i64, c: Rgb) {
        self.rect(x, y, w, 1, c);
        self.rect(x, y + h - 1, w, 1, c);
        self.rect(x, y, 1, h, c);
        self.rect(x + w - 1, y, 1, h, c);
    }

    /// ASCII `text` with its top-left corner at (x, y), every font pixel drawn as a
    /// `scale × scale` square; characters outside ASCII are drawn as blanks.
    fn text(&mut self, x: i64, y: i64, text: &str, scale: i64, c: Rgb) {
        for (i, ch) in text.chars().enumerate() {
            let glyph = BASIC_LEGACY.get(ch as usize).copied().unwrap_or([0; 8]);
            let gx = x + i as i64 * GLYPH * scale;
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..GLYPH {
                    // font8x8 stores the leftmost pixel of a row in the lowest bit.
                    if bits >> col & 1 == 1 {
                        self.rect(gx + col * scale, y + row as i64 * scale, scale, scale, c);
                    }
                }
            }
        }
    }

    /// Copy `other` into this canvas with its top-left corner at (x, y).
    fn blit(&mut self, other: &Canvas, x: i64, y: i64) {
        for yy in 0..other.h {
            for xx in 0..other.w {
                let i = 3 * (yy * other.w + xx);
                self.put(
                    x + xx as i64,
                    y + yy as i64,
                    [other.px[i], other.px[i + 1], other.px[i + 2]],
                );
            }
        }
    }
}

/// Glyph size of the font, pixels.
const GLYPH: i64 = 8;

/// Width in pixels of `text` at `scale`.
fn text_width(text: &str, scale: i64) -> i64 {
    text.chars().count() as i64 * GLYPH * scale
}

fn tension_colour(t: f64) -> Rgb {
    let s = (t / TENSION_SCALE).clamp(0.0, 1.0);
    [(40.0 + 215.0 * s) as u8, 60, (255.0 * (1.0 - s)) as u8]
}

/// World (x, z) → pixel coordinates: `scale` pixels per metre, the world point `centre`
/// drawn at the pixel `anchor`, z up.
#[derive(Clone, Copy)]
struct View {
    scale: f64,
    centre: (f64, f64),
    anchor: (f64, f64),
}

impl View {
    fn px(&self, x: f64, z: f64) -> (f64, f64) {
        (
            self.anchor.0 + (x - self.centre.0) * self.scale,
            self.anchor.1 - (z - self.centre.1) * self.scale,
        )
    }
}

/// Draw the spine, the reference paths and the targets through `view`; line widths and dots
/// are in units of `unit` pixels. `crosshair_targets` draws each target as a cross instead of
/// a disc, so the inset shows the vertebra's centre and its target apart at sub-millimetre
/// offsets.
fn draw_scene(cv: &mut Canvas, task: &BendTask, view: &View, unit: f64, crosshair_targets: bool) {
    let setup = task.setup();
    let layout = setup.task.params().layout();
    let reference = &setup.task.reference();
    let stride = (reference.len() / 200).max(1);
    for b in 0..setup.n_bodies {
        let (xi, zi) = (layout.x_position(b), layout.height(b));
        let mut prev: Option<(f64, f64)> = None;
        for k in (0..reference.len())
            .step_by(stride)
            .chain(std::iter::once(reference.len() - 1))
        {
            let s = reference.state(k);
            let p = view.px(s[xi], s[zi]);
            if let Some(q) = prev {
                cv.line(q, p, 0.6 * unit, REFERENCE_PATH);
            }
            prev = Some(p);
        }
        let s = reference.state(task.step_index());
        let p = view.px(s[xi], s[zi]);
        if crosshair_targets {
            let arm = 6.0 * unit;
            cv.line((p.0 - arm, p.1), (p.0 + arm, p.1), 0.5 * unit, TARGET);
            cv.line((p.0, p.1 - arm), (p.0, p.1 + arm), 0.5 * unit, TARGET);
        } else {
            cv.disc(p.0, p.1, 3.0 * unit, TARGET);
        }
    }

    // Cables, coloured by tension.
    let nodes = task.spine().node_positions();
    let tensions = task.spine().tensions(task.rest_lengths()).unwrap_or_default();
    for (j, c) in setup.task.params().cables.iter().enumerate() {
        let a = nodes[c.lower.body][c.lower.node];
        let b = nodes[c.upper.body][c.upper.node];
        let t = tensions.get(j).copied().unwrap_or(0.0);
        cv.line(view.px(a[0], a[2]), view.px(b[0], b[2]), 0.8 * unit, tension_colour(t));
    }

    // Vertebrae: legs from the centre (node 0) to every node, nodes as dots.
    for (b, body) in nodes.iter().enumerate() {
        let colour = if b == 0 { [90, 90, 90] } else { [20, 20, 20] };
        let c = view.px(body[0][0], body[0][2]);
        for p in &body[1..] {
            cv.line(c, view.px(p[0], p[2]), 1.5 * unit, colour);
        }
        for p in body {
            let q = view.px(p[0], p[2]);
            cv.disc(q.0, q.1, 2.5 * unit, NODE);
        }
        if crosshair_targets {
            cv.disc(c.0, c.1, 1.5 * unit, TEXT);
        }
    }
}

/// The time as text, in ms with as many decimals as the control period needs (`t = 512 ms`
/// at 1 ms, `t = 3.99 ms` at 10 µs).
fn time_label(time: f64, control_period: f64) -> String {
    let period_ms = control_period * 1e3;
    let decimals = if period_ms >= 1.0 {
        0
    } else {
        (-ultraspine_core::math::log10(period_ms)).ceil().clamp(0.0, 3.0) as usize
    };
    format!("t = {:.*} ms", decimals, time * 1e3)
}

/// The top-left text block: time and the top vertebra's position error.
fn draw_status(cv: &mut Canvas, task: &BendTask, margin: i64, scale: i64) {
    let (_, _, top_position_error, _) = task.errors();
    let lines = [
        time_label(task.spine().time(), task.setup().task.control_period()),
        format!("top error {:.2} mm", top_position_error * 1e3),
    ];
    let line_h = (GLYPH + 2) * scale;
    let w = lines.iter().map(|l| text_width(l, scale)).max().unwrap_or(0);
    cv.rect(margin - scale, margin - scale, w + 2 * scale, 2 * line_h + scale, WHITE);
    for (i, l) in lines.iter().enumerate() {
        cv.text(margin, margin + i as i64 * line_h, l, scale, TEXT);
    }
}

/// The top-right legend: "tension (N)", the colour bar from 0 to [`TENSION_SCALE`], and its
/// end values under its ends; returns the row below it.
fn draw_legend(cv: &mut Canvas, margin: i64, scale: i64) -> i64 {
    let title = "tension (N)";
    let (lo, hi) = ("0".to_string(), format!("{TENSION_SCALE:.0}"));
    let bar_w = text_width(title, scale);
    let bar_h = 6 * scale;
    let x = cv.w as i64 - margin - bar_w;
    let line_h = (GLYPH + 2) * scale;
    let height = 2 * line_h + bar_h + 2 * scale;
    cv.rect(x - scale, margin - scale, bar_w + 2 * scale, height, WHITE);
    cv.text(x, margin, title, scale, TEXT);
    let bar_y = margin + line_h;
    for i in 0..bar_w {
        let t = TENSION_SCALE * i as f64 / (bar_w - 1).max(1) as f64;
        cv.rect(x + i, bar_y, 1, bar_h, tension_colour(t));
    }
    let label_y = bar_y + bar_h + 2 * scale;
    cv.text(x, label_y, &lo, scale, TEXT);
    cv.text(x + bar_w - text_width(&hi, scale), label_y, &hi, scale, TEXT);
    margin + height
}

/// The inset under the legend (top right, where the spine, bending towards −x, leaves room):
/// the scene magnified around the top vertebra's current target, with a title and a scale bar.
fn draw_inset(cv: &mut Canvas, task: &BendTask, top: i64, margin: i64, scale: i64, unit: f64) {
    let size = (cv.w.min(cv.h) as f64 * 0.26) as usize;
    if size < 16 {
        return;
    }
    let layout = task.setup().task.params().layout();
    let vertebra = task.setup().n_bodies - 1;
    let target = task.setup().task.reference().state(task.step_index());
    let view = View {
        scale: size as f64 / INSET_WINDOW,
        centre: (target[layout.x_position(vertebra)], target[layout.height(vertebra)]),
        anchor: (size as f64 / 2.0, size as f64 / 2.0),
    };
    let mut inset = Canvas::new(size, size);
    draw_scene(&mut inset, task, &view, unit, true);
    let s = size as i64;
    let title = "top vertebra";
    inset.rect(0, 0, text_width(title, scale) + 3 * scale, (GLYPH + 3) * scale, WHITE);
    inset.text(2 * scale, 2 * scale, title, scale, TEXT);
    let bar = (INSET_BAR * view.scale).round() as i64;
    let label = format!("{:.0} mm", INSET_BAR * 1e3);
    let label_y = s - 2 * scale - GLYPH * scale;
    let bar_y = label_y - 3 * scale;
    inset.rect(
        0,
        bar_y - 2 * scale,
        bar.max(text_width(&label, scale)) + 4 * scale,
        s,
        WHITE,
    );
    inset.rect(2 * scale, bar_y, bar, scale, TEXT);
    inset.text(2 * scale, label_y, &label, scale, TEXT);
    inset.outline(0, 0, s, s, BORDER);
    cv.blit(&inset, cv.w as i64 - margin - s, top + margin);
}

/// Render `task` to a `height × width × 3` RGB buffer (row-major, top row first).
pub fn render(task: &BendTask, width: usize, height: usize, options: FrameOptions) -> Vec<u8> {
    let n = task.setup().n_bodies;
    let mut cv = Canvas::new(width, height);
    // World window: z from below the fixed vertebra to above the top one, x centred so the
    // (negative-x) bend stays in view; equal scales on both axes.
    let z_lo = -0.12;
    let z_hi = 0.1 * n as f64 + 0.12;
    let side = height.min(width) as f64;
    let view = View {
        scale: side / (z_hi - z_lo),
        centre: (-0.015 * n as f64, z_lo),
        anchor: (width as f64 / 2.0, height as f64),
    };
    let unit = (side / 240.0).max(1.0);
    // Text at one font pixel per screen pixel up to 800 px frames, then larger.
    let scale = (side as i64 / 400).max(1);
    let margin = 4 * scale;

    // Ground line under the fixed vertebra.
    let g = view.px(0.0, -0.075);
    cv.line(
        (0.0, g.1 + 2.0 * unit),
        (width as f64, g.1 + 2.0 * unit),
        unit,
        [200, 200, 200],
    );
    draw_scene(&mut cv, task, &view, unit, false);
    draw_status(&mut cv, task, margin, scale);
    let below_legend = draw_legend(&mut cv, margin, scale);
    if options.inset {
        draw_inset(&mut cv, task, below_legend, margin, scale, unit);
    }
    cv.px
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_time_label_has_the_decimals_of_the_control_period() {
        assert_eq!(time_label(0.512, 1e-3), "t = 512 ms");
        assert_eq!(time_label(0.00399, 1e-5), "t = 3.99 ms");
        assert_eq!(time_label(0.0, 1e-4), "t = 0.0 ms");
    }

    #[test]
    fn text_draws_the_font_glyphs_left_pixel_first() {
        let mut cv = Canvas::new(8, 8);
        cv.text(0, 0, "L", 1, TEXT);
        // font8x8's 'L': the stem is columns 1 and 2 from the left (bits 1, 2 of 0x06).
        let row3: Vec<usize> = (0..8).filter(|&x| cv.px[3 * (3 * 8 + x)] == TEXT[0]).collect();
        assert_eq!(row3, vec![1, 2]);
        assert_eq!(text_width("ab", 2), 32);
    }
}
