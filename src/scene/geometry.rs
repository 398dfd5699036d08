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
//! Invariant: a pixel has a ground point iff `cell[i] != NO_CELL` iff `range[i]` is finite.

use std::sync::Arc;

use ndarray::Array2;

use super::{Camera, Scene};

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
/// Points more than ~84° to the side have no azimuth bin; this bounds the polar grid's
/// width whatever the camera (a point near the camera's foot can have any Y/X).
const MAX_LATERAL_SLOPE: f32 = 10.0;
/// A polar bin is stored as `azimuth << POLAR_RANGE_BITS | range`.
pub const POLAR_RANGE_BITS: u32 = 16;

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

/// Bins of (lateral slope `Y/X`, range `√(X²+Y²)`) around the camera; a pixel's bin
/// `(a, r)` is packed as `a << POLAR_RANGE_BITS | r`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolarGrid {
    pub t0: f32,
    pub dt: f32,
    pub na: usize,
    pub dr: f32,
    pub nr: usize,
}

pub(crate) struct Geometry {
    /// Optical depth, `INFINITY` where unknown or above the horizon; shared with the
    /// `depth` feature field rather than copied.
    pub depth_field: Arc<Array2<f32>>,
    /// Ground-grid cell, `NO_CELL` for pixels without a ground point.
    pub cell: Vec<u32>,
    /// Horizontal distance from the camera's foot, `INFINITY` without a ground point.
    pub range: Vec<f32>,
    /// Packed polar-grid bin, `NO_CELL` without a ground point or azimuth.
    pub polar: Vec<u32>,
    pub grid: GroundGrid,
    pub polar_grid: PolarGrid,
}

/// Per-pixel rays without per-pixel matrix products: the ground-frame ray of pixel
/// `(x, y)` is `a[x]·R₀ + b(y)·R₁ + R₂` (columns of the camera rotation).
struct Rays {
    a: Vec<f32>,
    cols: [[f32; 3]; 3],
    cy: f32,
    fy: f32,
}

impl Rays {
    fn new(cam: &Camera, w: usize) -> Rays {
        let k = cam.intrinsics;
        let rot = cam.rotation();
        let col = |j: usize| [rot[0][j], rot[1][j], rot[2][j]];
        Rays {
            a: (0..w).map(|x| (x as f32 - k.cx) / k.fx).collect(),
            cols: [col(0), col(1), col(2)],
            cy: k.cy,
            fy: k.fy,
        }
    }

    /// The part of the ray shared by a row.
    #[inline]
    fn row(&self, y: usize) -> [f32; 3] {
        let b = (y as f32 - self.cy) / self.fy;
        let [_, r1, r2] = self.cols;
        [r1[0] * b + r2[0], r1[1] * b + r2[1], r1[2] * b + r2[2]]
    }

    #[inline]
    fn ray(&self, row: &[f32; 3], x: usize) -> [f32; 3] {
        let (ax, r0) = (self.a[x], self.cols[0]);
        [
            row[0] + ax * r0[0],
            row[1] + ax * r0[1],
            row[2] + ax * r0[2],
        ]
    }
}

impl Geometry {
    pub fn compute(scene: &Scene) -> Geometry {
        let (w, h) = (scene.width as usize, scene.height as usize);
        let n = w * h;
        let cam = &scene.camera;
        let rays = Rays::new(cam, w);
        let max_r2 = scene.max_range * scene.max_range;
        let cam_h = cam.pose.height;
        let mut depth_field = Array2::from_elem((h, w), f32::INFINITY);
        // A fresh `from_elem` array is in standard layout, so this is the whole array.
        let depth = depth_field.as_slice_mut().unwrap_or_default();
        let mut range = vec![f32::INFINITY; n];
        let (mut xmin, mut xmax) = (f32::INFINITY, f32::NEG_INFINITY);
        let (mut ymin, mut ymax) = (f32::INFINITY, f32::NEG_INFINITY);
        let (mut tmin, mut tmax) = (f32::INFINITY, f32::NEG_INFINITY);

        // Pass 1: depth, range and the extent of the ground points. Ground points are
        // recomputed in pass 2 rather than stored: arithmetic is cheaper than memory here.
        for y in 0..h {
            let row = rays.row(y);
            for x in 0..w {
                let i = y * w + x;
                let ray = rays.ray(&row, x);
                let t = match &scene.depth {
                    Some(d) => d[i],
                    None if ray[2] < -1e-6 => cam_h / -ray[2],
                    None => continue,
                };
                if !t.is_finite() {
                    continue;
                }
                depth[i] = t;
                let (px, py) = (t * ray[0], t * ray[1]);
                let r2 = px * px + py * py;
                if r2 > max_r2 {
                    continue;
                }
                range[i] = r2.sqrt();
                xmin = xmin.min(px);
                xmax = xmax.max(px);
                ymin = ymin.min(py);
                ymax = ymax.max(py);
                if px > MIN_FORWARD_M && (py / px).abs() <= MAX_LATERAL_SLOPE {
                    let slope = py / px;
                    tmin = tmin.min(slope);
                    tmax = tmax.max(slope);
                }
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
        // Polar grid: the lateral slope Y/X is monotonic in azimuth for X > 0.
        let dt = FRONTAL_COLUMNS_PER_BIN / cam.intrinsics.fx;
        let polar_grid = PolarGrid {
            t0: if tmin.is_finite() { tmin } else { 0.0 },
            dt,
            na: if tmin.is_finite() {
                ((tmax - tmin) / dt) as usize + 1
            } else {
                0
            },
            dr: FRONTAL_RANGE_BIN_M,
            nr: (scene.max_range / FRONTAL_RANGE_BIN_M) as usize + 2,
        };

        // Pass 2: grid cells and polar bins.
        let mut cell = vec![NO_CELL; n];
        let mut polar = vec![NO_CELL; n];
        let (inv_cell, inv_dt, inv_dr) = (1.0 / grid.cell, 1.0 / dt, 1.0 / polar_grid.dr);
        for y in 0..h {
            let row = rays.row(y);
            for x in 0..w {
                let i = y * w + x;
                if !range[i].is_finite() {
                    continue;
                }
                let ray = rays.ray(&row, x);
                let (px, py) = (depth[i] * ray[0], depth[i] * ray[1]);
                let fx = (px - grid.x0) * inv_cell;
                let fy = (py - grid.y0) * inv_cell;
                if !(fx >= 0.0 && fy >= 0.0 && (fx as usize) < grid.nx && (fy as usize) < grid.ny) {
                    // Only rounding can put a point outside; drop it to keep the invariant.
                    range[i] = f32::INFINITY;
                    continue;
                }
                cell[i] = (fy as usize * grid.nx + fx as usize) as u32;
                if px > MIN_FORWARD_M && (py / px).abs() <= MAX_LATERAL_SLOPE {
                    let a = ((py / px - polar_grid.t0) * inv_dt) as usize;
                    let r = (range[i] * inv_dr) as usize;
                    if a < polar_grid.na && r < polar_grid.nr {
                        polar[i] = ((a as u32) << POLAR_RANGE_BITS) | r as u32;
                    }
                }
            }
        }
        Geometry {
            depth_field: Arc::new(depth_field),
            cell,
            range,
            polar,
            grid,
            polar_grid,
        }
    }

    /// The ground point `(X, Y)` of pixel `(x, y)`, recomputed from its depth.
    pub fn ground_point(&self, cam: &Camera, w: usize, x: usize, y: usize) -> Option<[f32; 2]> {
        let i = y * w + x;
        if self.cell[i] == NO_CELL {
            return None;
        }
        let ray = cam.ray_ground(x as f32, y as f32);
        let t = *self.depth().get(i)?;
        Some([t * ray[0], t * ray[1]])
    }

    /// The optical depth of every pixel, row-major.
    pub fn depth(&self) -> &[f32] {
        // Standard layout by construction, so this is never the empty fallback.
        self.depth_field.as_slice().unwrap_or_default()
    }
}
