//! A small CPU rasteriser for `rgb_array` frames: the side view (x–z plane) of the spine,
//! the reference paths of the vertebra centres, the current targets, and the cables coloured
//! by tension (blue slack to red at [`TENSION_SCALE`]).

use crate::bend::BendTask;

/// Tension drawn fully red, N.
pub const TENSION_SCALE: f64 = 50.0;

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

    fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            let i = 3 * (y as usize * self.w + x as usize);
            self.px[i..i + 3].copy_from_slice(&c);
        }
    }

    fn disc(&mut self, cx: f64, cy: f64, r: f64, c: [u8; 3]) {
        let (x0, x1) = ((cx - r).floor() as i64, (cx + r).ceil() as i64);
        let (y0, y1) = ((cy - r).floor() as i64, (cy + r).ceil() as i64);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (dx, dy) = (x as f64 - cx, y as f64 - cy);
                if dx * dx + dy * dy <= r * r {
                    self.put(x, y, c);
                }
            }
        }
    }

    /// A line of half-width `r` (pixels) from a to b.
    fn line(&mut self, a: (f64, f64), b: (f64, f64), r: f64, c: [u8; 3]) {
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
}

fn tension_colour(t: f64) -> [u8; 3] {
    let s = (t / TENSION_SCALE).clamp(0.0, 1.0);
    [(40.0 + 215.0 * s) as u8, 60, (255.0 * (1.0 - s)) as u8]
}

/// Render `task` to a `height × width × 3` RGB buffer (row-major, top row first).
pub fn render(task: &BendTask, width: usize, height: usize) -> Vec<u8> {
    let setup = task.setup();
    let n = setup.n_bodies;
    let mut cv = Canvas::new(width, height);
    // World window: z from below the fixed vertebra to above the top one, x centred so the
    // (negative-x) bend stays in view; equal scales on both axes.
    let z_lo = -0.12;
    let z_hi = 0.1 * n as f64 + 0.12;
    let span = z_hi - z_lo;
    let scale = (height.min(width)) as f64 / span;
    let x_mid = -0.015 * n as f64;
    let to_px = |x: f64, z: f64| {
        (
            width as f64 / 2.0 + (x - x_mid) * scale,
            height as f64 - (z - z_lo) * scale,
        )
    };
    let unit = (height.min(width) as f64 / 240.0).max(1.0);

    // Ground line under the fixed vertebra.
    let g = to_px(0.0, -0.075);
    cv.line(
        (0.0, g.1 + 2.0 * unit),
        (width as f64, g.1 + 2.0 * unit),
        unit,
        [200, 200, 200],
    );

    // Reference paths of the vertebra centres.
    let layout = setup.task.params().layout();
    let reference = setup.task.reference();
    for b in 0..n {
        let (xi, zi) = (layout.x_position(b), layout.height(b));
        let mut prev: Option<(f64, f64)> = None;
        let stride = (reference.len() / 200).max(1);
        for k in (0..reference.len())
            .step_by(stride)
            .chain(std::iter::once(reference.len() - 1))
        {
            let s = reference.state(k);
            let p = to_px(s[xi], s[zi]);
            if let Some(q) = prev {
                cv.line(q, p, 0.6 * unit, [150, 200, 150]);
            }
            prev = Some(p);
        }
        let s = reference.state(task.step_index());
        let p = to_px(s[xi], s[zi]);
        cv.disc(p.0, p.1, 3.0 * unit, [0, 170, 0]);
    }

    // Cables, coloured by tension.
    let nodes = task.spine().node_positions();
    let tensions = task.spine().tensions(task.rest_lengths()).unwrap_or_default();
    for (j, c) in setup.task.params().cables.iter().enumerate() {
        let a = nodes[c.lower.body][c.lower.node];
        let b = nodes[c.upper.body][c.upper.node];
        let t = tensions.get(j).copied().unwrap_or(0.0);
        cv.line(to_px(a[0], a[2]), to_px(b[0], b[2]), 0.8 * unit, tension_colour(t));
    }

    // Vertebrae: legs from the centre to every node, nodes as dots.
    for (b, body) in nodes.iter().enumerate() {
        let colour = if b == 0 { [90, 90, 90] } else { [20, 20, 20] };
        let c = to_px(body[0][0], body[0][2]);
        for p in &body[1..] {
            cv.line(c, to_px(p[0], p[2]), 1.5 * unit, colour);
        }
        for p in body {
            let q = to_px(p[0], p[2]);
            cv.disc(q.0, q.1, 2.5 * unit, [230, 140, 0]);
        }
    }
    cv.px
}
