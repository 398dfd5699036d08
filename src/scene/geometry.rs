//! Back-projection of every pixel to the ground frame, and the grids fields are built on.
//!
//! Takes a scene; produces per pixel its optical depth and its cell in a Cartesian
//! [`GroundGrid`] (for distance transforms); ground points are recomputed from depth and
//! ray where needed rather than stored. On first use it also groups the pixels by their
//! bin in a [`PolarGrid`] around the camera (for frontal distances) and lists the grid
//! cells some pixel lands in (the only cells distance fields read).
//!
//! - With a depth map, a pixel's point is `depth × ray`, rotated into the ground frame;
//!   pixels without a measurement have no point.
//! - Without depth, the flat-ground model intersects the ray with `Z = 0`; rays at or above
//!   the horizon have no point (they are "infinitely far": distances read `INFINITY` and
//!   predicates about the location are false there).
//! - Points farther than the scene's range limit from the camera have no point either.
//!
//! Invariant: a pixel has a ground point iff `cell[i] != NO_CELL`.
//!
//! The per-pixel loops are branch-free over zipped row slices so that they vectorise on
//! baseline x86-64 (SSE2): selects instead of `continue`, conversions of clamped values
//! instead of saturating casts, and no 32-bit integer multiplies.

use std::sync::{Arc, OnceLock};

use ndarray::Array2;

use super::edt::RowCells;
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

/// Bins of (lateral slope `Y/X`, range `√(X²+Y²)`) around the camera's foot.
///
/// A ground point's lateral slope is its viewing ray's `ray_y / ray_x` (the point is
/// `depth × ray`), so the azimuth bin is a property of the pixel alone, monotonic along
/// each image row: the pixels of a run of bins are one run of columns per row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolarGrid {
    pub t0: f32,
    pub dt: f32,
    pub na: usize,
    pub dr: f32,
    pub nr: usize,
}

impl PolarGrid {
    /// The (fractional) azimuth bin of a lateral slope; bin `a` is `a ≤ key < a + 1`.
    #[inline]
    fn key(&self, slope: f32) -> f32 {
        (slope - self.t0) / self.dt
    }

    /// The range bin of a horizontal range; every indexed pixel's is inside the grid.
    #[inline]
    pub fn range_bin(&self, range: f32) -> usize {
        // A multiplication (the reciprocal is hoisted out of callers' loops).
        ((range * (1.0 / self.dr)) as usize).min(self.nr.saturating_sub(1))
    }
}

pub(crate) struct Geometry {
    /// Optical depth, `INFINITY` where unknown or above the horizon; shared with the
    /// `depth` feature field rather than copied.
    pub depth_field: Arc<Array2<f32>>,
    /// Ground-grid cell, `NO_CELL` for pixels without a ground point.
    pub cell: Vec<u32>,
    pub grid: GroundGrid,
    pub polar_grid: PolarGrid,
    /// Built on the first frontal distance, shared by all of them.
    by_azimuth: OnceLock<AzimuthIndex>,
    /// The grid cells some pixel lands in; built on the first distance field.
    used_cells: OnceLock<RowCells>,
    rays: Rays,
    width: usize,
}

/// The pixels with a polar bin, grouped by azimuth bin (a counting sort): bin `a` holds
/// entries `start[a]..start[a + 1]`, each a pixel index, in increasing order, and its
/// horizontal range. A frontal distance visits only the bins its object occupies.
pub(crate) struct AzimuthIndex {
    start: Vec<u32>,
    pixel: Vec<u32>,
    range: Vec<f32>,
}

impl AzimuthIndex {
    /// The pixels of azimuth bin `a` and their horizontal ranges.
    pub fn bin(&self, a: usize) -> (&[u32], &[f32]) {
        let (lo, hi) = (self.start[a] as usize, self.start[a + 1] as usize);
        (&self.pixel[lo..hi], &self.range[lo..hi])
    }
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
}

impl Geometry {
    pub fn compute(scene: &Scene) -> Geometry {
        let (w, h) = (scene.width as usize, scene.height as usize);
        let n = w * h;
        let cam = &scene.camera;
        let rays = Rays::new(cam, w);
        let max_r2 = scene.max_range * scene.max_range;
        let cam_h = cam.pose.height;
        let [r0x, r0y, r0z] = rays.cols[0];
        // Pass 1: the optical depth, and the extent of the ground points. Pass 2 recomputes
        // the points, which is cheaper than storing them. Every array is written once, a
        // row at a time, by branch-free loops over zipped slices (so they vectorise).
        let mut depth: Vec<f32> = Vec::with_capacity(n);
        let (mut xmin, mut xmax) = (f32::INFINITY, f32::NEG_INFINITY);
        let (mut ymin, mut ymax) = (f32::INFINITY, f32::NEG_INFINITY);
        let (mut tmin, mut tmax) = (f32::INFINITY, f32::NEG_INFINITY);
        for y in 0..h {
            let row = rays.row(y);
            match &scene.depth {
                // Finite and positive or `INFINITY`, by the scene's invariant.
                Some(d) => depth.extend_from_slice(&d[y * w..(y + 1) * w]),
                None => depth.extend(rays.a.iter().map(|&a| {
                    let z = row[2] + a * r0z;
                    if z < -1e-6 {
                        cam_h / -z
                    } else {
                        f32::INFINITY
                    }
                })),
            }
            for (&a, &t) in rays.a.iter().zip(&depth[y * w..]) {
                let (rx, ry) = (row[0] + a * r0x, row[1] + a * r0y);
                let (px, py) = (t * rx, t * ry);
                let valid = t.is_finite() & (px * px + py * py <= max_r2);
                let (vx, vy) = if valid {
                    (px, py)
                } else {
                    (f32::NAN, f32::NAN)
                };
                // `min`/`max` ignore NaN.
                xmin = xmin.min(vx);
                xmax = xmax.max(vx);
                ymin = ymin.min(vy);
                ymax = ymax.max(vy);
                let slope = ry / rx;
                let has_azimuth = valid & (px > MIN_FORWARD_M) & (slope.abs() <= MAX_LATERAL_SLOPE);
                let vs = if has_azimuth { slope } else { f32::NAN };
                tmin = tmin.min(vs);
                tmax = tmax.max(vs);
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

        // Pass 2: grid cells, computed into a row buffer by a branch-free loop that
        // vectorises. The cell index is formed in `f32`, exact because a grid has far
        // fewer than 2²⁴ cells (`MAX_GRID_CELLS` plus its border), and SSE2 has no 32-bit
        // integer multiply.
        debug_assert!(grid.len() < 1 << 24);
        let inv_cell = 1.0 / grid.cell;
        let (nx, ny) = (grid.nx as f32, grid.ny as f32);
        let mut cell: Vec<u32> = Vec::with_capacity(n);
        let mut row_cells = vec![NO_CELL; w];
        for y in 0..h {
            let row = rays.row(y);
            let columns = rays
                .a
                .iter()
                .zip(&depth[y * w..(y + 1) * w])
                .zip(&mut row_cells);
            for ((&a, &t), out) in columns {
                let (px, py) = (t * (row[0] + a * r0x), t * (row[1] + a * r0y));
                let fx = (px - grid.x0) * inv_cell;
                let fy = (py - grid.y0) * inv_cell;
                // Only rounding can put a point outside; such a pixel has no point.
                let valid = t.is_finite()
                    & (px * px + py * py <= max_r2)
                    & (fx >= 0.0)
                    & (fy >= 0.0)
                    & (fx < nx)
                    & (fy < ny);
                // Clamped first (`max` also maps NaN to 0), so the conversions are in range.
                let (cx, cy) = (fx.min(nx - 1.0).max(0.0), fy.min(ny - 1.0).max(0.0));
                // SAFETY: `cx`, `cy` and the index are finite, non-negative and below 2²⁴.
                let index: u32 = unsafe {
                    let (ix, iy): (i32, i32) = (cx.to_int_unchecked(), cy.to_int_unchecked());
                    (iy as f32 * nx + ix as f32).to_int_unchecked::<i32>() as u32
                };
                *out = if valid { index } else { NO_CELL };
            }
            cell.extend_from_slice(&row_cells);
        }
        // `depth` has `h · w` entries by construction, so the fallback is never taken.
        let depth_field = Array2::from_shape_vec((h, w), depth)
            .unwrap_or_else(|_| Array2::from_elem((h, w), f32::INFINITY));
        Geometry {
            depth_field: Arc::new(depth_field),
            cell,
            grid,
            polar_grid,
            by_azimuth: OnceLock::new(),
            used_cells: OnceLock::new(),
            rays,
            width: w,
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

    /// The grid cells some pixel lands in (the only ones distance fields read), by grid
    /// row; computed on first use.
    pub fn used_cells(&self) -> &RowCells {
        self.used_cells.get_or_init(|| {
            let mut used = vec![false; self.grid.len()];
            for &c in self.cell.iter().filter(|&&c| c != NO_CELL) {
                used[c as usize] = true;
            }
            RowCells::from_mask(&used, self.grid.ny, self.grid.nx)
        })
    }

    /// The pixels grouped by azimuth bin, computed on first use.
    pub fn by_azimuth(&self) -> &AzimuthIndex {
        self.by_azimuth.get_or_init(|| self.compute_azimuth_index())
    }

    #[cfg(test)]
    /// Pixel `p`'s azimuth bin and horizontal range, when its ground point has both; the
    /// same arithmetic as [`Geometry::polar_row`], so it agrees with the index.
    pub fn polar(&self, p: usize) -> Option<(usize, f32)> {
        let (y, x) = (p / self.width, p % self.width);
        let (mut bin, mut range) = ([NO_CELL], [f32::INFINITY]);
        let span = p..p + 1;
        self.polar_row::<true>(
            y,
            x,
            &self.cell[span.clone()],
            &self.depth()[span],
            &mut bin,
            &mut range,
        );
        (bin[0] != NO_CELL).then(|| (bin[0] as usize, range[0]))
    }

    /// Calls `visit(pixel, bin, range)` for each of `pixels` (increasing indices) that
    /// has a polar bin; the same values as [`Geometry::polar`]. Consecutive pixels of a row
    /// (an object mask's horizontal runs) go through the vectorised row loop together.
    pub fn polar_each(&self, pixels: &[u32], mut visit: impl FnMut(u32, usize, f32)) {
        let w = self.width;
        let (mut bins, mut ranges) = (Vec::new(), Vec::new());
        let mut rest = pixels;
        while let Some(&first) = rest.first() {
            let (y, x0) = (first as usize / w, first as usize % w);
            // The run: consecutive indices, up to the end of the row.
            let run = rest
                .iter()
                .enumerate()
                .take(w - x0)
                .take_while(|&(k, &p)| p as usize == first as usize + k)
                .count();
            let span = first as usize..first as usize + run;
            bins.resize(run, NO_CELL);
            ranges.resize(run, f32::INFINITY);
            self.polar_row::<true>(
                y,
                x0,
                &self.cell[span.clone()],
                &self.depth()[span],
                &mut bins,
                &mut ranges,
            );
            for (k, (&a, &range)) in bins.iter().zip(&ranges).enumerate() {
                if a != NO_CELL {
                    visit(first + k as u32, a as usize, range);
                }
            }
            rest = &rest[run..];
        }
    }

    /// Azimuth bins (`NO_CELL` without one) and horizontal ranges of the pixels of row `y`
    /// from column `x0` on, given their cells and depths. Branch-free over zipped slices, so
    /// it vectorises. A point has an azimuth when it lies far enough forward of the
    /// camera's foot and not too far to the side (as in `Geometry::compute`'s extents).
    /// `RANGES = false` leaves `ranges` alone (counting needs only the bins), with the bins
    /// computed exactly as with `true`. A valid cell lies within the range limit, so its
    /// range bin is always inside the grid.
    #[inline]
    fn polar_row<const RANGES: bool>(
        &self,
        y: usize,
        x0: usize,
        cells: &[u32],
        depths: &[f32],
        bins: &mut [u32],
        ranges: &mut [f32],
    ) {
        let row = self.rays.row(y);
        let [r0x, r0y, _] = self.rays.cols[0];
        let polar = self.polar_grid;
        let na = polar.na as f32;
        let columns = self.rays.a[x0..]
            .iter()
            .zip(cells)
            .zip(depths)
            .zip(bins.iter_mut().zip(ranges));
        for (((&a, &c), &t), (bin, range)) in columns {
            let (rx, ry) = (row[0] + a * r0x, row[1] + a * r0y);
            let slope = ry / rx;
            let key = polar.key(slope);
            let (px, py) = (t * rx, t * ry);
            let ok = (c != NO_CELL)
                & (px > MIN_FORWARD_M)
                & (slope.abs() <= MAX_LATERAL_SLOPE)
                & (key >= 0.0)
                & (key < na);
            // Clamped first (`max` also maps NaN to 0), so the conversion needs no
            // saturation and the loop vectorises.
            // SAFETY: the clamped key is finite and within `0..na`.
            let index: i32 = unsafe { key.min(na - 1.0).max(0.0).to_int_unchecked() };
            *bin = if ok { index as u32 } else { NO_CELL };
            if RANGES {
                let r = (px * px + py * py).sqrt();
                *range = if ok { r } else { f32::INFINITY };
            }
        }
    }

    fn compute_azimuth_index(&self) -> AzimuthIndex {
        let w = self.width;
        let h = self.cell.len() / w.max(1);
        let depth = self.depth();
        let (mut bins, mut ranges) = (vec![NO_CELL; w], vec![f32::INFINITY; w]);
        let row_polar = |y: usize, bins: &mut [u32], ranges: &mut [f32], with_ranges: bool| {
            let span = y * w..(y + 1) * w;
            let (cells, depths) = (&self.cell[span.clone()], &depth[span]);
            if cells.iter().all(|&c| c == NO_CELL) {
                // Sky: no pixel of the row has a bin.
                bins.fill(NO_CELL);
            } else if with_ranges {
                self.polar_row::<true>(y, 0, cells, depths, bins, ranges);
            } else {
                self.polar_row::<false>(y, 0, cells, depths, bins, ranges);
            }
        };
        // Counting sort, one row at a time so the bins never need an image-sized buffer:
        // count, prefix sums, then place (recomputing a row is cheaper than storing it).
        let mut start = vec![0u32; self.polar_grid.na + 1];
        for y in 0..h {
            row_polar(y, &mut bins, &mut ranges, false);
            for &a in bins.iter().filter(|&&a| a != NO_CELL) {
                start[a as usize + 1] += 1;
            }
        }
        for a in 1..start.len() {
            start[a] += start[a - 1];
        }
        let total = start.last().copied().unwrap_or(0) as usize;
        let mut next = start.clone();
        let (mut pixel, mut range) = (vec![0u32; total], vec![0f32; total]);
        for y in 0..h {
            row_polar(y, &mut bins, &mut ranges, true);
            for (x, (&a, &r)) in bins.iter().zip(&ranges).enumerate() {
                if a != NO_CELL {
                    let k = &mut next[a as usize];
                    pixel[*k as usize] = (y * w + x) as u32;
                    range[*k as usize] = r;
                    *k += 1;
                }
            }
        }
        AzimuthIndex {
            start,
            pixel,
            range,
        }
    }

    /// The optical depth of every pixel, row-major.
    pub fn depth(&self) -> &[f32] {
        // Standard layout by construction, so this is never the empty fallback.
        self.depth_field.as_slice().unwrap_or_default()
    }
}
