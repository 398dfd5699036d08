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
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                let point = match &scene.depth {
                    Some(d) if d[i].is_finite() => {
                        depth[i] = d[i];
                        Some(cam.point_at_depth(x as f32, y as f32, d[i]))
                    }
                    Some(_) => None,
                    None => cam.ground_hit(x as f32, y as f32).map(|[px, py, t]| {
                        depth[i] = t;
                        [px, py, 0.0]
                    }),
                };
                let Some([px, py, pz]) = point else { continue };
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
