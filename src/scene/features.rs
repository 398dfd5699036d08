//! The built-in per-pixel feature fields, each an `H × W` array of `f32`.
//!
//! Takes a scene and a [`FeatureKey`]; produces the field. Definitions (also in
//! `docs/scene-format.md`):
//! - `terrain`: the terrain id of the pixel (see [`Scene::terrain_id`]).
//! - `depth`: optical depth in metres, `INFINITY` where unknown or above the horizon.
//! - `slope`: degrees between the local surface normal and the vertical, from the 3-D
//!   points of the depth map (central differences two pixels apart); 0 on the flat-ground
//!   model and where a neighbour has no depth measurement.
//! - `distance_to(c)`: metres on the ground plane to the nearest ground point of class
//!   `c`. Object classes contribute their *ground contact*: with the flat-ground model the
//!   bottom pixel of every vertical run of mask pixels (where the object stands), with a
//!   depth map every mask pixel's point dropped onto the ground. Terrain classes contribute
//!   every pixel. Pixels of the class itself read 0; pixels without a ground point, and
//!   every pixel when the class is absent, read `INFINITY`. Exact Euclidean distance on a
//!   [`GroundGrid`](super::GroundGrid), so accurate to about one cell diagonal.
//! - `frontal_distance(o)`: how far the pixel's ground point lies *in front of* object
//!   `o`, i.e. between `o` and the camera: along the pixel's viewing direction on the
//!   ground, the range of the nearest contact point of `o` at or beyond the pixel minus the
//!   pixel's range. `INFINITY` when no part of `o` lies behind the pixel in its direction.
//!   `is_in_front_of(o, α)` is `frontal_distance(o) ≤ α`: the object extended by α toward
//!   the camera.
//! - `in_the_way`: 1 when the four ground points [`IN_THE_WAY_OFFSET_M`] away along ±X and
//!   ±Y all fall on traversable pixels (a traversable terrain and no object), else 0; the
//!   paper's `is_in_the_way`. A point that projects outside the image is read at the
//!   nearest pixel inside it: the ground just below the image is the ground the bottom row
//!   shows (the paper counted it as blocked, so the whole near edge of a sidewalk read "not
//!   in the way" and was labelled safe, while the same sidewalk a metre on was not).
//! - `terrain_mark`: the terrain-mark id (0 without a mark map).
//! - `within_parking_lines`: 1 when the ground point lies between two parking-line points
//!   at most [`PARKING_BAY_MAX_WIDTH_M`] apart, along the ground's Y axis or its X axis.
//! - `available_parking_lines`: 1 everywhere when the scene shows any parking line, else 0.

use std::borrow::Cow;
use std::fmt;
use std::sync::Arc;

use ndarray::Array2;

use super::edt::Edt;
use super::geometry::NO_CELL;
use super::{Intrinsics, Scene, SceneError};

/// The paper's neighbourhood for `is_in_the_way`: 1 m on each side.
pub const IN_THE_WAY_OFFSET_M: f32 = 1.0;
/// Two parking lines at most this far apart bound a parking bay.
pub const PARKING_BAY_MAX_WIDTH_M: f32 = 3.5;

/// Names one feature field of a scene.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FeatureKey {
    Terrain,
    DistanceTo(String),
    FrontalDistance(String),
    InTheWay,
    Slope,
    Depth,
    TerrainMark,
    WithinParkingLines,
    AvailableParkingLines,
}

impl FeatureKey {
    /// Parses the language's spelling: `terrain`, `distance_to(person)`, …
    pub fn parse(text: &str) -> Option<FeatureKey> {
        let text = text.trim();
        if let Some((head, rest)) = text.split_once('(') {
            let arg = rest.strip_suffix(')')?.trim();
            if arg.is_empty() {
                return None;
            }
            return match head.trim() {
                "distance_to" => Some(FeatureKey::DistanceTo(arg.to_string())),
                "frontal_distance" => Some(FeatureKey::FrontalDistance(arg.to_string())),
                _ => None,
            };
        }
        Some(match text {
            "terrain" => FeatureKey::Terrain,
            "in_the_way" => FeatureKey::InTheWay,
            "slope" => FeatureKey::Slope,
            "depth" => FeatureKey::Depth,
            "terrain_mark" => FeatureKey::TerrainMark,
            "within_parking_lines" => FeatureKey::WithinParkingLines,
            "available_parking_lines" => FeatureKey::AvailableParkingLines,
            _ => return None,
        })
    }
}

impl fmt::Display for FeatureKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FeatureKey::Terrain => f.write_str("terrain"),
            FeatureKey::DistanceTo(c) => write!(f, "distance_to({c})"),
            FeatureKey::FrontalDistance(c) => write!(f, "frontal_distance({c})"),
            FeatureKey::InTheWay => f.write_str("in_the_way"),
            FeatureKey::Slope => f.write_str("slope"),
            FeatureKey::Depth => f.write_str("depth"),
            FeatureKey::TerrainMark => f.write_str("terrain_mark"),
            FeatureKey::WithinParkingLines => f.write_str("within_parking_lines"),
            FeatureKey::AvailableParkingLines => f.write_str("available_parking_lines"),
        }
    }
}

pub(crate) fn compute(scene: &Scene, key: &FeatureKey) -> Result<Arc<Array2<f32>>, SceneError> {
    let values = match key {
        // Shared with the back-projection, which computes it anyway.
        FeatureKey::Depth => return Ok(Arc::clone(&scene.geometry().depth_field)),
        FeatureKey::Terrain => scene.terrain.iter().map(|&t| t as f32).collect(),
        FeatureKey::Slope => slope(scene),
        FeatureKey::DistanceTo(class) => distance_to(scene, class),
        FeatureKey::FrontalDistance(class) => frontal_distance(scene, class),
        FeatureKey::InTheWay => in_the_way(scene),
        FeatureKey::TerrainMark => match &scene.terrain_marks {
            Some(m) => m.iter().map(|&t| t as f32).collect(),
            None => vec![0.0; scene.len()],
        },
        FeatureKey::WithinParkingLines => within_parking_lines(scene),
        FeatureKey::AvailableParkingLines => {
            let any = scene
                .parking_lines
                .as_ref()
                .is_some_and(|m| m.iter().any(|&b| b));
            vec![if any { 1.0 } else { 0.0 }; scene.len()]
        }
    };
    let shape = (scene.height as usize, scene.width as usize);
    Array2::from_shape_vec(shape, values)
        .map(Arc::new)
        .map_err(|e| {
            SceneError::invalid(
                std::path::Path::new(super::IN_MEMORY),
                format!("internal error shaping `{key}`: {e}"),
            )
        })
}

/// Pixels whose ground point stands for the object's position on the ground.
#[inline(never)] // keeps each field visible in profiles
fn contact_pixels<'a>(scene: &Scene, mask: &[bool], pixels: &'a [u32]) -> Cow<'a, [u32]> {
    if scene.depth.is_some() {
        // Every mask pixel: the mask's own list, not a copy.
        return Cow::Borrowed(pixels);
    }
    // Flat ground: the bottom pixel of each vertical run (no mask pixel right below).
    let w = scene.width as usize;
    Cow::Owned(
        pixels
            .iter()
            .copied()
            .filter(|&p| mask.get(p as usize + w).is_none_or(|&below| !below))
            .collect(),
    )
}

/// Marks the ground cells of the class's sites (see [`contact_pixels`]; terrain classes
/// contribute every pixel, read straight off the terrain map) and returns the class's own
/// pixels, which read 0, with whether any site has a cell.
#[inline(never)] // keeps each field visible in profiles
fn mark_sites<'a>(scene: &'a Scene, class: &str, site_cells: &mut [bool]) -> (bool, &'a [u32]) {
    let cell = &scene.geometry().cell;
    let mut any = false;
    let mut mark = |c: u32| {
        if c != NO_CELL {
            site_cells[c as usize] = true;
            any = true;
        }
    };
    if let (Some(mask), Some(pixels)) = (scene.objects.get(class), scene.object_pixels.get(class)) {
        for &p in contact_pixels(scene, mask, pixels).iter() {
            mark(cell[p as usize]);
        }
        return (any, pixels);
    }
    if let Some(id) = scene.terrain_id(class) {
        for (&t, &c) in scene.terrain.iter().zip(cell) {
            if t == id {
                mark(c);
            }
        }
    }
    (any, &[])
}

#[inline(never)] // keeps each field visible in profiles
fn distance_to(scene: &Scene, class: &str) -> Vec<f32> {
    let n = scene.len();
    let g = scene.geometry();
    let grid = g.grid;
    let mut site_cells = vec![false; grid.len()];
    let (any, own) = mark_sites(scene, class, &mut site_cells);
    if !any {
        let mut out = vec![f32::INFINITY; n];
        for &p in own {
            out[p as usize] = 0.0;
        }
        return out;
    }
    let mut d = Vec::new();
    Edt::new().squared_at(&site_cells, grid.ny, grid.nx, g.used_cells(), &mut d);
    // Metres once per cell, on the (smaller) grid rather than per pixel.
    for v in &mut d {
        *v = v.sqrt() * grid.cell;
    }
    // `NO_CELL` clamps to one extra infinite entry: a branch-free gather.
    let len = d.len();
    d.push(f32::INFINITY);
    let mut out: Vec<f32> = g.cell.iter().map(|&c| d[(c as usize).min(len)]).collect();
    for &p in own {
        out[p as usize] = 0.0;
    }
    out
}

#[inline(never)] // keeps each field visible in profiles
fn frontal_distance(scene: &Scene, class: &str) -> Vec<f32> {
    let (w, n) = (scene.width as usize, scene.len());
    let (Some(mask), Some(pixels)) = (scene.objects.get(class), scene.object_pixels.get(class))
    else {
        return vec![f32::INFINITY; n];
    };
    let g = scene.geometry();
    let polar = g.polar_grid;
    let nr = polar.nr;
    // Range columns only for the directions the object occupies (a person spans a few of
    // hundreds): nearest contact range per bin, then a suffix minimum along each column.
    let mut slot_of = vec![u32::MAX; polar.na];
    let mut occupied = Vec::new();
    let mut columns: Vec<f32> = Vec::new();
    g.polar_each(&contact_pixels(scene, mask, pixels), |_, a, range| {
        if slot_of[a] == u32::MAX {
            slot_of[a] = occupied.len() as u32;
            occupied.push(a);
            columns.resize(columns.len() + nr, f32::INFINITY);
        }
        let v = &mut columns[slot_of[a] as usize * nr + polar.range_bin(range)];
        *v = v.min(range);
    });
    for column in columns.chunks_exact_mut(nr) {
        let mut best = f32::INFINITY;
        for v in column.iter_mut().rev() {
            best = best.min(*v);
            *v = best;
        }
    }
    // Row by row, so that each output row is written once while it is in cache: fill it,
    // then place the pixels of every occupied bin that fall in it (a bin's pixels are in
    // increasing order, so each bin keeps a cursor).
    let index = g.by_azimuth();
    let mut bins: Vec<(&[u32], &[f32], &[f32])> = occupied
        .iter()
        .zip(columns.chunks_exact(nr))
        .map(|(&a, column)| {
            let (pixels, ranges) = index.bin(a);
            (pixels, ranges, column)
        })
        .collect();
    let mut out = Vec::with_capacity(n);
    for row_end in (1..=n / w.max(1)).map(|y| y * w) {
        let row_start = out.len();
        out.resize(row_end, f32::INFINITY);
        let row = &mut out[row_start..];
        for (pixels, ranges, column) in &mut bins {
            // A few pixels per row and bin: walking beats a binary search (cache misses).
            let here = pixels
                .iter()
                .position(|&p| p as usize >= row_end)
                .unwrap_or(pixels.len());
            for (&p, &range) in pixels[..here].iter().zip(&ranges[..here]) {
                let ahead = column[polar.range_bin(range)];
                if ahead.is_finite() {
                    row[p as usize - row_start] = (ahead - range).max(0.0);
                }
            }
            (*pixels, *ranges) = (&pixels[here..], &ranges[here..]);
        }
    }
    for &p in pixels {
        out[p as usize] = 0.0;
    }
    out
}

#[inline(never)] // keeps each field visible in profiles
fn in_the_way(scene: &Scene) -> Vec<f32> {
    let (w, h) = (scene.width as usize, scene.height as usize);
    let n = w * h;
    // Traversable pixels, plus one `false` entry that off-image neighbours point at.
    let mut free: Vec<bool> = Vec::with_capacity(n + 1);
    free.extend(scene.terrain.iter().map(|&t| scene.traversable[t as usize]));
    free.push(false);
    for pixels in scene.object_pixels.values() {
        for &p in pixels {
            free[p as usize] = false;
        }
    }
    let g = scene.geometry();
    let depth = g.depth();
    let cam = &scene.camera;
    let k = cam.intrinsics;
    // A pixel's point in camera coordinates is depth · (a, b, 1); the four neighbours are
    // that plus fixed camera-frame vectors, so each costs one division, not a transform.
    let d = IN_THE_WAY_OFFSET_M;
    let offsets = [[d, 0.0, 0.0], [-d, 0.0, 0.0], [0.0, d, 0.0], [0.0, -d, 0.0]]
        .map(|o| cam.rotate_to_camera(o));
    let a: Vec<f32> = (0..w).map(|x| (x as f32 - k.cx) / k.fx).collect();
    let mut out = Vec::with_capacity(n);
    // Per row: each neighbour's pixel index (or the `false` entry) in a branch-free loop
    // over zipped slices that vectorises, then the lookups.
    let mut neighbours = [(); 4].map(|_| vec![n as u32; w]);
    for y in 0..h {
        let row = Row {
            a: &a,
            b: (y as f32 - k.cy) / k.fy,
            cells: &g.cell[y * w..(y + 1) * w],
            depths: &depth[y * w..(y + 1) * w],
            height: h,
        };
        if row.cells.iter().all(|&c| c == NO_CELL) {
            // Sky: no ground point in the row, so nothing is in the way.
            out.resize(out.len() + w, 0.0);
            continue;
        }
        for (offset, index) in offsets.iter().zip(neighbours.iter_mut()) {
            if n < 1 << 24 {
                row.neighbours::<true>(k, *offset, index);
            } else {
                row.neighbours::<false>(k, *offset, index);
            }
        }
        let [n0, n1, n2, n3] = &neighbours;
        out.extend(
            n0.iter()
                .zip(n1)
                .zip(n2)
                .zip(n3)
                .map(|(((&i0, &i1), &i2), &i3)| {
                    let all_free = free[i0 as usize]
                        & free[i1 as usize]
                        & free[i2 as usize]
                        & free[i3 as usize];
                    if all_free {
                        1.0
                    } else {
                        0.0
                    }
                }),
        );
    }
    out
}

/// One image row for [`in_the_way`]: the columns' ray coordinates `a`, the row's `b`, the
/// row's cells and depths, and the image's size.
struct Row<'a> {
    a: &'a [f32],
    b: f32,
    cells: &'a [u32],
    depths: &'a [f32],
    height: usize,
}

impl Row<'_> {
    /// Each pixel's neighbour at camera-frame `offset`: its pixel index (the nearest pixel
    /// inside the image when it projects outside), or `w · h` (the `false` entry) when it
    /// lies behind the camera or the pixel has no ground point. `SMALL`: the image has fewer than 2²⁴ pixels, so the index is
    /// exact in `f32` (four lanes); otherwise it is formed in `f64`. Either way there is
    /// no 32-bit integer multiply, which SSE2 lacks, so the loop vectorises.
    #[inline(always)]
    fn neighbours<const SMALL: bool>(&self, k: Intrinsics, offset: [f32; 3], index: &mut [u32]) {
        let [ox, oy, oz] = offset;
        let (w, h) = (self.a.len(), self.height);
        let (wf, hf, none) = (w as f32, h as f32, (w * h) as u32);
        let columns = self.a.iter().zip(self.cells).zip(self.depths).zip(index);
        for (((&ax, &cell), &t), index) in columns {
            let z = t + oz;
            let inv = 1.0 / z;
            // Nearest pixel: +0.5 then truncate (`round` is a libm call on baseline x86-64).
            let u = k.fx * (t * ax + ox) * inv + k.cx + 0.5;
            let v = k.fy * (t * self.b + oy) * inv + k.cy + 0.5;
            // Off the image counts as the nearest pixel in it (see the module docs).
            let inside = (cell != NO_CELL) & (z > 1e-4);
            // Clamped first (`max` also maps NaN to 0), so the conversions need no
            // saturation.
            let (uc, vc) = (u.max(0.0).min(wf - 1.0), v.max(0.0).min(hf - 1.0));
            // SAFETY: `uc` and `vc` are within `0..w` and `0..h` (NaN became 0), so the index
            // is below `w · h ≤ MAX_PIXELS < 2³¹` (and below 2²⁴, exact in `f32`, if SMALL).
            let at: i32 = unsafe {
                let (ui, vi): (i32, i32) = (uc.to_int_unchecked(), vc.to_int_unchecked());
                if SMALL {
                    (vi as f32 * wf + ui as f32).to_int_unchecked()
                } else {
                    (vi as f64 * w as f64 + ui as f64).to_int_unchecked()
                }
            };
            *index = if inside { at as u32 } else { none };
        }
    }
}

#[inline(never)] // keeps each field visible in profiles
fn slope(scene: &Scene) -> Vec<f32> {
    let (w, h) = (scene.width as usize, scene.height as usize);
    // Zeroed lazily by the allocator, so the flat-ground model touches no page.
    let mut out = vec![0.0; w * h];
    let Some(depth) = &scene.depth else {
        return out;
    };
    if w < 2 || h < 2 {
        return out;
    }
    // Camera-frame points depth · (a, b, 1); the normal is compared with the camera-frame
    // vertical, so nothing is rotated per pixel.
    let cam = &scene.camera;
    let k = cam.intrinsics;
    let up = cam.rotate_to_camera([0.0, 0.0, 1.0]);
    let a: Vec<f32> = (0..w).map(|x| (x as f32 - k.cx) / k.fx).collect();
    let b: Vec<f32> = (0..h).map(|y| (y as f32 - k.cy) / k.fy).collect();
    const STEP: usize = 2;
    for y in 0..h {
        let (y0, y1) = (y.saturating_sub(STEP), (y + STEP).min(h - 1));
        let (row, above, below) = (
            &depth[y * w..(y + 1) * w],
            &depth[y0 * w..(y0 + 1) * w],
            &depth[y1 * w..(y1 + 1) * w],
        );
        let out_row = &mut out[y * w..(y + 1) * w];
        // Border columns clamp their neighbours; the interior has fixed offsets and a
        // branch-free loop the compiler can vectorise.
        let one = |x: usize| {
            let (x0, x1) = (x.saturating_sub(STEP), (x + STEP).min(w - 1));
            slope_deg(
                [row[x0], row[x1], above[x], below[x]],
                [a[x0], a[x1], a[x]],
                [b[y], b[y0], b[y1]],
                up,
            )
        };
        if w <= 2 * STEP {
            for (x, o) in out_row.iter_mut().enumerate() {
                *o = one(x);
            }
            continue;
        }
        for x in (0..STEP).chain(w - STEP..w) {
            out_row[x] = one(x);
        }
        let m = w - 2 * STEP;
        let (left, right) = (&row[..m], &row[2 * STEP..]);
        let (up_row, down_row) = (&above[STEP..w - STEP], &below[STEP..w - STEP]);
        let (al, ar, ac) = (&a[..m], &a[2 * STEP..], &a[STEP..w - STEP]);
        let inner = &mut out_row[STEP..w - STEP];
        let by = [b[y], b[y0], b[y1]];
        for i in 0..m {
            inner[i] = slope_deg(
                [left[i], right[i], up_row[i], down_row[i]],
                [al[i], ar[i], ac[i]],
                by,
                up,
            );
        }
    }
    out
}

/// The slope in degrees from the depths of the left, right, upper and lower neighbours
/// (`t`), their ray coordinates `a` (left, right, centre column) and `b` (centre, upper,
/// lower row); 0 when a neighbour has no depth or the normal is degenerate.
#[inline(always)]
fn slope_deg(t: [f32; 4], a: [f32; 3], b: [f32; 3], up: [f32; 3]) -> f32 {
    let point = |t: f32, a: f32, b: f32| [t * a, t * b, t];
    let (l, r) = (point(t[0], a[0], b[0]), point(t[1], a[1], b[0]));
    let (tp, bt) = (point(t[2], a[2], b[1]), point(t[3], a[2], b[2]));
    let p = [r[0] - l[0], r[1] - l[1], r[2] - l[2]];
    let q = [bt[0] - tp[0], bt[1] - tp[1], bt[2] - tp[2]];
    let nrm = [
        p[1] * q[2] - p[2] * q[1],
        p[2] * q[0] - p[0] * q[2],
        p[0] * q[1] - p[1] * q[0],
    ];
    let vertical = nrm[0] * up[0] + nrm[1] * up[1] + nrm[2] * up[2];
    let total = nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2];
    let horizontal = (total - vertical * vertical).max(0.0).sqrt();
    let s = atan2_deg(horizontal, vertical.abs());
    let finite = t[0].is_finite() && t[1].is_finite() && t[2].is_finite() && t[3].is_finite();
    if finite && s.is_finite() {
        s
    } else {
        0.0
    }
}

/// `atan2(y, x)` in degrees for `y, x ≥ 0`, within 0.01° of the exact value; several
/// times faster than `f32::atan2`, which dominated the slope field.
#[inline(always)]
fn atan2_deg(y: f32, x: f32) -> f32 {
    // Branch-free selects (min/max), so callers' loops vectorise.
    let (lo, hi) = (y.min(x), y.max(x));
    let r = lo / hi;
    // Minimax polynomial for atan on [0, 1] (max error about 1e-5 rad).
    let r2 = r * r;
    let atan = r
        * (0.999_866
            + r2 * (-0.330_299_5 + r2 * (0.180_141 + r2 * (-0.085_133 + r2 * 0.020_835_1))));
    let angle = if y < x {
        atan
    } else {
        std::f32::consts::FRAC_PI_2 - atan
    };
    angle.to_degrees()
}

#[inline(never)] // keeps each field visible in profiles
fn within_parking_lines(scene: &Scene) -> Vec<f32> {
    let n = scene.len();
    let mut out = vec![0.0; n];
    let Some(lines) = &scene.parking_lines else {
        return out;
    };
    let g = scene.geometry();
    let grid = g.grid;
    let mut on_line = vec![false; grid.len()];
    for i in 0..n {
        if lines[i] && g.cell[i] != NO_CELL {
            on_line[g.cell[i] as usize] = true;
        }
    }
    let within = bay_cells(
        &on_line,
        grid.nx,
        grid.ny,
        PARKING_BAY_MAX_WIDTH_M / grid.cell,
    );
    for (o, &c) in out.iter_mut().zip(&g.cell) {
        if c != NO_CELL && within[c as usize] {
            *o = 1.0;
        }
    }
    out
}

/// Cells with line cells on both sides along one grid axis, at most `max_gap` cells apart.
fn bay_cells(line: &[bool], nx: usize, ny: usize, max_gap: f32) -> Vec<bool> {
    let mut within = vec![false; line.len()];
    // `gap(before) + gap(after)` along a line of cells, via two running scans.
    let mut scan = |idx: &dyn Fn(usize) -> usize, len: usize, before: &mut Vec<f32>| {
        before.clear();
        let mut last = f32::INFINITY;
        for k in 0..len {
            last = if line[idx(k)] { 0.0 } else { last + 1.0 };
            before.push(last);
        }
        let mut next = f32::INFINITY;
        for k in (0..len).rev() {
            next = if line[idx(k)] { 0.0 } else { next + 1.0 };
            if before[k] + next <= max_gap {
                within[idx(k)] = true;
            }
        }
    };
    let mut buf = Vec::new();
    for iy in 0..ny {
        scan(&|k| iy * nx + k, nx, &mut buf);
    }
    for ix in 0..nx {
        scan(&|k| k * nx + ix, ny, &mut buf);
    }
    within
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::*;
    use crate::scenegen::{generate_parts, SceneSpec};

    /// Generated scenes: with a depth map, on the flat-ground model, and with a rolled
    /// camera looking steeply down (rays behind the camera's foot, slanted bins).
    fn scenes() -> Vec<Scene> {
        let spec = SceneSpec::new(200, 113, 5);
        let with_depth = generate_parts(&spec).unwrap();
        let mut flat = generate_parts(&SceneSpec {
            with_depth: false,
            ..spec.clone()
        })
        .unwrap();
        flat.depth = None;
        let mut rolled = flat.clone();
        rolled.pose.roll_deg = 20.0;
        rolled.pose.pitch_deg = 55.0;
        [with_depth, flat, rolled]
            .into_iter()
            .map(|parts| parts.into_scene(None).unwrap())
            .collect()
    }

    /// The `f64` index form (images of 2²⁴ pixels or more) agrees with the `f32` one.
    #[test]
    fn in_the_way_neighbour_indices_agree_in_both_forms() {
        for scene in scenes() {
            let (w, h) = (scene.width as usize, scene.height as usize);
            let g = scene.geometry();
            let k = scene.camera.intrinsics;
            let a: Vec<f32> = (0..w).map(|x| (x as f32 - k.cx) / k.fx).collect();
            let (mut small, mut large) = (vec![0; w], vec![0; w]);
            let mut inside = 0;
            for y in 0..h {
                let row = Row {
                    a: &a,
                    b: (y as f32 - k.cy) / k.fy,
                    cells: &g.cell[y * w..(y + 1) * w],
                    depths: &g.depth()[y * w..(y + 1) * w],
                    height: h,
                };
                for offset in [[1.0, 0.0, 0.3], [-0.7, 0.2, -0.4]] {
                    row.neighbours::<true>(k, offset, &mut small);
                    row.neighbours::<false>(k, offset, &mut large);
                    assert_eq!(small, large, "row {y}");
                    inside += small.iter().filter(|&&i| (i as usize) < w * h).count();
                }
            }
            assert!(inside > w * h / 4, "{inside} neighbours inside the image");
        }
    }

    #[test]
    fn the_azimuth_index_holds_every_binned_pixel_once_in_order() {
        for scene in scenes() {
            let g = scene.geometry();
            let index = g.by_azimuth();
            let mut seen = vec![false; scene.len()];
            for a in 0..g.polar_grid.na {
                let (pixels, ranges) = index.bin(a);
                assert!(pixels.windows(2).all(|p| p[0] < p[1]), "bin {a} in order");
                for (&p, &range) in pixels.iter().zip(ranges) {
                    assert_eq!(g.polar(p as usize), Some((a, range)), "pixel {p}");
                    assert!(!std::mem::replace(&mut seen[p as usize], true));
                }
            }
            for (p, &s) in seen.iter().enumerate() {
                assert_eq!(
                    s,
                    g.polar(p).is_some(),
                    "pixel {p} indexed iff it has a bin"
                );
            }
            assert!(seen.iter().filter(|&&s| s).count() > scene.len() / 3);
            // Visiting runs of pixels gives each pixel's own polar bin.
            let some: Vec<u32> = (0..scene.len() as u32).filter(|p| p % 7 < 4).collect();
            let mut visited = Vec::new();
            g.polar_each(&some, |p, a, range| visited.push((p, a, range)));
            let expected: Vec<(u32, usize, f32)> = some
                .iter()
                .filter_map(|&p| g.polar(p as usize).map(|(a, r)| (p, a, r)))
                .collect();
            assert_eq!(visited, expected);
        }
    }

    /// `frontal_distance` against its definition, pixel by pixel: the nearest contact of
    /// the object in the pixel's azimuth bin at or beyond its range bin, minus its range.
    #[test]
    fn frontal_distance_matches_its_definition() {
        for scene in scenes() {
            let g = scene.geometry();
            let polar = g.polar_grid;
            for class in ["person", "pole", "car", "tree", "wall", "entrance"] {
                let (mask, pixels) = (&scene.objects[class], &scene.object_pixels[class]);
                let mut contacts: HashMap<usize, Vec<f32>> = HashMap::new();
                for &p in contact_pixels(&scene, mask, pixels).iter() {
                    if let Some((a, range)) = g.polar(p as usize) {
                        contacts.entry(a).or_default().push(range);
                    }
                }
                let field = frontal_distance(&scene, class);
                for p in 0..scene.len() {
                    let expected = if mask[p] {
                        0.0
                    } else if let Some((a, range)) = g.polar(p) {
                        let ahead = contacts
                            .get(&a)
                            .into_iter()
                            .flatten()
                            .filter(|&&r| polar.range_bin(r) >= polar.range_bin(range))
                            .fold(f32::INFINITY, |m, &r| m.min(r));
                        if ahead.is_finite() {
                            (ahead - range).max(0.0)
                        } else {
                            f32::INFINITY
                        }
                    } else {
                        f32::INFINITY
                    };
                    assert_eq!(field[p], expected, "{class}, pixel {p}");
                }
                let finite = field.iter().filter(|v| v.is_finite()).count();
                assert!(
                    pixels.is_empty() || finite > pixels.len(),
                    "{class}: {finite}"
                );
            }
        }
    }
}
