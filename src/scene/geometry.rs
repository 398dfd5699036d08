//! Back-projection of every pixel to the ground frame, and the grids fields are built on.
//!
//! Takes a scene; produces per pixel its ground-frame point `(X, Y, Z)` and optical depth,
//! its cell in a Cartesian [`GroundGrid`] (for distance transforms) and in a
//! [`PolarGrid`] around the camera (for frontal distances).
//!
//! - With a depth map, a pixel's point is `depth × ray`, rotated into the ground frame;
//!   pixels without a measurement have no point.
//! - Without depth, the flat-ground model intersects the ray with `Z = 0`; rays at or above
//!   the horizon have no point (they are "infinitely far": distances read `INFINITY` and
//!   predicates about the location are false there).
//! - Points farther than the scene's range limit from the camera have no point either.
//!
//! Invariant: `gx[i]` is finite iff `cell[i] != NO_CELL`.

use super::Scene;

/// Marks a pixel without a grid cell.
pub const NO_CELL: u32 = u32::MAX;
/// The finest ground grid cell, metres.
pub const MIN_CELL_M: f32 = 0.05;
/// Grids are coarsened beyond this many cells so that one distance transform stays
/// well under a millisecond on a 960×540 scene.
pub const MAX_GRID_CELLS: usize = 1 << 17;
/// Width of a frontal-distance azimuth bin, in image columns (at the principal point).
pub const FRONTAL_COLUMNS_PER_BIN: f32 = 4.0;
/// Radial resolution of the frontal-distance grid, metres.
pub const FRONTAL_RANGE_BIN_M: f32 = 0.1;
/// Points this close to the camera's vertical (or behind it) have no azimuth.
const MIN_FORWARD_M: f32 = 0.05;

/// An axis-aligned grid on the ground: cell `(ix, iy)` covers
/// `[x0 + ix·cell, x0 + (ix+1)·cell) × [y0 + iy·cell, …)`, stored at `iy · nx + ix`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundGrid {
    pub x0: f32,
    pub y0: f32,
    pub cell: f32,
    pub nx: usize,
    pub ny: usize,
}

impl GroundGrid {
    #[inline]
    pub fn cell_of(&self, x: f32, y: f32) -> Option<usize> {
        let fx = (x - self.x0) / self.cell;
        let fy = (y - self.y0) / self.cell;
        if fx >= 0.0 && fy >= 0.0 && (fx as usize) < self.nx && (fy as usize) < self.ny {
            Some(fy as usize * self.nx + fx as usize)
        } else {
            None
        }
    }

    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Bins of (lateral slope `Y/X`, range `√(X²+Y²)`) around the camera; bin `(a, r)` is
/// stored at `a · nr + r` so that one viewing direction is contiguous.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolarGrid {
    pub t0: f32,
    pub dt: f32,
    pub na: usize,
    pub dr: f32,
    pub nr: usize,
}

pub(crate) struct Geometry {
    pub gx: Vec<f32>,
    pub gy: Vec<f32>,
    pub gz: Vec<f32>,
    pub depth: Vec<f32>,
    pub cell: Vec<u32>,
    pub range: Vec<f32>,
    pub polar: Vec<u32>,
    pub grid: GroundGrid,
    pub polar_grid: PolarGrid,
}

impl Geometry {
    pub fn compute(scene: &Scene) -> Geometry {
        let (w, h) = (scene.width as usize, scene.height as usize);
        let n = w * h;
        let cam = &scene.camera;
        let max_r2 = scene.max_range * scene.max_range;
        let mut gx = vec![f32::NAN; n];
        let mut gy = vec![f32::NAN; n];
        let mut gz = vec![f32::NAN; n];
        let mut depth = vec![f32::INFINITY; n];
        let (mut xmin, mut xmax) = (f32::INFINITY, f32::NEG_INFINITY);
        let (mut ymin, mut ymax) = (f32::INFINITY, f32::NEG_INFINITY);
        // The ground-frame ray of pixel (x, y) is a·R₀ + b·R₁ + R₂ (columns of the
        // rotation), with a per column and b per row: no per-pixel matrix product.
        let k = cam.intrinsics;
        let rot = cam.rotation();
        let col = |j: usize| [rot[0][j], rot[1][j], rot[2][j]];
        let (r0, r1, r2) = (col(0), col(1), col(2));
        let a: Vec<f32> = (0..w).map(|x| (x as f32 - k.cx) / k.fx).collect();
        let cam_h = cam.pose.height;
        for y in 0..h {
            let b = (y as f32 - k.cy) / k.fy;
            let row = [r1[0] * b + r2[0], r1[1] * b + r2[1], r1[2] * b + r2[2]];
            for (x, &ax) in a.iter().enumerate() {
                let i = y * w + x;
                let ray = [
                    row[0] + ax * r0[0],
                    row[1] + ax * r0[1],
                    row[2] + ax * r0[2],
                ];
                let (t, pz) = match &scene.depth {
                    Some(d) => {
                        let t = d[i];
                        if !t.is_finite() {
                            continue;
                        }
                        (t, cam_h + t * ray[2])
                    }
                    None => {
                        if ray[2] > -1e-6 {
                            continue;
                        }
                        (cam_h / -ray[2], 0.0)
                    }
                };
                depth[i] = t;
                let (px, py) = (t * ray[0], t * ray[1]);
                if px * px + py * py > max_r2 {
                    continue;
                }
                gx[i] = px;
                gy[i] = py;
                gz[i] = pz;
                xmin = xmin.min(px);
                xmax = xmax.max(px);
                ymin = ymin.min(py);
                ymax = ymax.max(py);
            }
        }

        let grid = if xmin.is_finite() {
            let (ex, ey) = (xmax - xmin, ymax - ymin);
            let cell = MIN_CELL_M.max(((ex * ey) / MAX_GRID_CELLS as f32).sqrt());
            GroundGrid {
                x0: xmin,
                y0: ymin,
                cell,
                // One extra cell so that the maximum lands inside.
                nx: (ex / cell) as usize + 1,
                ny: (ey / cell) as usize + 1,
            }
        } else {
            GroundGrid {
                x0: 0.0,
                y0: 0.0,
                cell: MIN_CELL_M,
                nx: 0,
                ny: 0,
            }
        };
        let mut cell = vec![NO_CELL; n];
        for i in 0..n {
            if gx[i].is_finite() {
                // A point can fall just outside through rounding; then it has no cell,
                // and we drop its ground point to keep the invariant.
                match grid.cell_of(gx[i], gy[i]) {
                    Some(c) => cell[i] = c as u32,
                    None => gx[i] = f32::NAN,
                }
            }
        }

        // Polar grid: the lateral slope t = Y/X is monotonic in azimuth for X > 0.
        let k = &cam.intrinsics;
        let dt = FRONTAL_COLUMNS_PER_BIN / k.fx;
        let (mut tmin, mut tmax) = (f32::INFINITY, f32::NEG_INFINITY);
        let mut range = vec![f32::INFINITY; n];
        for i in 0..n {
            if gx[i].is_finite() && gx[i] > MIN_FORWARD_M {
                let t = gy[i] / gx[i];
                tmin = tmin.min(t);
                tmax = tmax.max(t);
                range[i] = (gx[i] * gx[i] + gy[i] * gy[i]).sqrt();
            }
        }
        let polar_grid = if tmin.is_finite() {
            PolarGrid {
                t0: tmin,
                dt,
                na: ((tmax - tmin) / dt) as usize + 1,
                dr: FRONTAL_RANGE_BIN_M,
                nr: (scene.max_range / FRONTAL_RANGE_BIN_M) as usize + 2,
            }
        } else {
            PolarGrid {
                t0: 0.0,
                dt,
                na: 0,
                dr: FRONTAL_RANGE_BIN_M,
                nr: 0,
            }
        };
        let mut polar = vec![NO_CELL; n];
        for i in 0..n {
            if range[i].is_finite() {
                let a = (((gy[i] / gx[i]) - polar_grid.t0) / dt) as usize;
                let r = (range[i] / polar_grid.dr) as usize;
                if a < polar_grid.na && r < polar_grid.nr {
                    polar[i] = (a * polar_grid.nr + r) as u32;
                }
            }
        }
        Geometry {
            gx,
            gy,
            gz,
            depth,
            cell,
            range,
            polar,
            grid,
            polar_grid,
        }
    }
}
