//! The built-in per-pixel feature fields, each an `H × W` array of `f32`.
//!
//! Takes a scene and a [`FeatureKey`]; produces the field. Definitions (also in
//! `docs/scene-format.md`):
//! - `terrain`: the terrain id of the pixel (see [`Scene::terrain_id`]).
//! - `depth`: optical depth in metres, `INFINITY` where unknown or above the horizon.
//! - `slope`: degrees between the local surface normal and the vertical, from the 3-D
//!   points of the depth map (central differences two pixels apart); 0 on the flat-ground
//!   model and where a neighbour has no point.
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
//!   ±Y all project into the image onto traversable pixels (a traversable terrain and no
//!   object), else 0; the paper's `is_in_the_way`.
//! - `terrain_mark`: the terrain-mark id (0 without a mark map).
//! - `within_parking_lines`: 1 when the ground point lies between two parking-line points
//!   at most [`PARKING_BAY_MAX_WIDTH_M`] apart, along the ground's Y axis or its X axis.
//! - `available_parking_lines`: 1 everywhere when the scene shows any parking line, else 0.

use std::fmt;

use ndarray::Array2;

use super::edt::Edt;
use super::geometry::NO_CELL;
use super::{Scene, SceneError};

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

pub(crate) fn compute(scene: &Scene, key: &FeatureKey) -> Result<Array2<f32>, SceneError> {
    let values = match key {
        FeatureKey::Terrain => scene.terrain.iter().map(|&t| t as f32).collect(),
        FeatureKey::Depth => scene.geometry().depth.clone(),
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
    Array2::from_shape_vec(shape, values).map_err(|e| {
        SceneError::invalid(
            std::path::Path::new(super::IN_MEMORY),
            format!("internal error shaping `{key}`: {e}"),
        )
    })
}

/// Pixels whose ground point stands for the object's position on the ground.
fn contact_pixels(scene: &Scene, mask: &[bool]) -> Vec<u32> {
    let (w, h) = (scene.width as usize, scene.height as usize);
    if scene.depth.is_some() {
        return (0..mask.len())
            .filter(|&i| mask[i])
            .map(|i| i as u32)
            .collect();
    }
    let mut out = Vec::new();
    for y in 0..h {
        let row = &mask[y * w..(y + 1) * w];
        if y + 1 == h {
            out.extend((0..w).filter(|&x| row[x]).map(|x| (y * w + x) as u32));
        } else {
            let below = &mask[(y + 1) * w..(y + 2) * w];
            out.extend(
                (0..w)
                    .filter(|&x| row[x] && !below[x])
                    .map(|x| (y * w + x) as u32),
            );
        }
    }
    out
}

/// The class's site pixels and, for objects, its mask (whose pixels read 0).
fn class_sites<'a>(scene: &'a Scene, class: &str) -> (Vec<u32>, Option<&'a [bool]>) {
    if let Some(mask) = scene.objects.get(class) {
        return (contact_pixels(scene, mask), Some(mask));
    }
    match scene.terrain_id(class) {
        Some(id) => (
            (0..scene.terrain.len())
                .filter(|&i| scene.terrain[i] == id)
                .map(|i| i as u32)
                .collect(),
            None,
        ),
        None => (Vec::new(), None),
    }
}

fn distance_to(scene: &Scene, class: &str) -> Vec<f32> {
    let n = scene.len();
    let (sites, own) = class_sites(scene, class);
    let g = scene.geometry();
    let grid = g.grid;
    let mut site_cells = vec![false; grid.len()];
    let mut any = false;
    for &p in &sites {
        let c = g.cell[p as usize];
        if c != NO_CELL {
            site_cells[c as usize] = true;
            any = true;
        }
    }
    let mut out = vec![f32::INFINITY; n];
    if any {
        let mut d2 = Vec::new();
        Edt::new().squared(&site_cells, grid.ny, grid.nx, &mut d2);
        for (o, &c) in out.iter_mut().zip(&g.cell) {
            if c != NO_CELL {
                *o = d2[c as usize].sqrt() * grid.cell;
            }
        }
    }
    if let Some(mask) = own {
        for (o, &m) in out.iter_mut().zip(mask) {
            if m {
                *o = 0.0;
            }
        }
    }
    out
}

fn frontal_distance(scene: &Scene, class: &str) -> Vec<f32> {
    let n = scene.len();
    let mut out = vec![f32::INFINITY; n];
    let Some(mask) = scene.objects.get(class) else {
        return out;
    };
    let g = scene.geometry();
    let pg = g.polar_grid;
    // Nearest contact range per bin, then a suffix minimum along each direction.
    let mut next = vec![f32::INFINITY; pg.na * pg.nr];
    let mut any = false;
    for p in contact_pixels(scene, mask) {
        let c = g.polar[p as usize];
        if c != NO_CELL {
            let slot = &mut next[c as usize];
            *slot = slot.min(g.range[p as usize]);
            any = true;
        }
    }
    if any {
        for dir in next.chunks_exact_mut(pg.nr.max(1)) {
            let mut best = f32::INFINITY;
            for v in dir.iter_mut().rev() {
                best = best.min(*v);
                *v = best;
            }
        }
        for i in 0..n {
            let c = g.polar[i];
            if c != NO_CELL {
                let ahead = next[c as usize];
                if ahead.is_finite() {
                    out[i] = (ahead - g.range[i]).max(0.0);
                }
            }
        }
    }
    for (o, &m) in out.iter_mut().zip(mask) {
        if m {
            *o = 0.0;
        }
    }
    out
}

fn in_the_way(scene: &Scene) -> Vec<f32> {
    let (w, h) = (scene.width as usize, scene.height as usize);
    let n = w * h;
    let mut free: Vec<bool> = scene
        .terrain
        .iter()
        .map(|&t| scene.traversable[t as usize])
        .collect();
    for mask in scene.objects.values() {
        for (f, &m) in free.iter_mut().zip(mask) {
            *f &= !m;
        }
    }
    let g = scene.geometry();
    let cam = &scene.camera;
    let d = IN_THE_WAY_OFFSET_M;
    let offsets = [[d, 0.0], [-d, 0.0], [0.0, d], [0.0, -d]];
    let traversable_at = |p: [f32; 3]| -> bool {
        let Some([u, v, _]) = cam.project(p) else {
            return false;
        };
        let (u, v) = (u.round(), v.round());
        if u < 0.0 || v < 0.0 || u >= w as f32 || v >= h as f32 {
            return false;
        }
        free[v as usize * w + u as usize]
    };
    let mut out = vec![0.0; n];
    for i in 0..n {
        if !g.gx[i].is_finite() {
            continue;
        }
        let (x, y, z) = (g.gx[i], g.gy[i], g.gz[i]);
        if offsets
            .iter()
            .all(|o| traversable_at([x + o[0], y + o[1], z]))
        {
            out[i] = 1.0;
        }
    }
    out
}

fn slope(scene: &Scene) -> Vec<f32> {
    let (w, h) = (scene.width as usize, scene.height as usize);
    let mut out = vec![0.0; w * h];
    if scene.depth.is_none() {
        return out;
    }
    let g = scene.geometry();
    const STEP: usize = 2;
    let point = |i: usize| [g.gx[i], g.gy[i], g.gz[i]];
    for y in 0..h {
        let (y0, y1) = (y.saturating_sub(STEP), (y + STEP).min(h - 1));
        for x in 0..w {
            let (x0, x1) = (x.saturating_sub(STEP), (x + STEP).min(w - 1));
            if x0 == x1 || y0 == y1 {
                continue;
            }
            let (l, r) = (point(y * w + x0), point(y * w + x1));
            let (t, b) = (point(y0 * w + x), point(y1 * w + x));
            let a = [r[0] - l[0], r[1] - l[1], r[2] - l[2]];
            let c = [b[0] - t[0], b[1] - t[1], b[2] - t[2]];
            let nrm = [
                a[1] * c[2] - a[2] * c[1],
                a[2] * c[0] - a[0] * c[2],
                a[0] * c[1] - a[1] * c[0],
            ];
            let horizontal = (nrm[0] * nrm[0] + nrm[1] * nrm[1]).sqrt();
            let s = horizontal.atan2(nrm[2].abs()).to_degrees();
            // NaN when a neighbour has no point: documented as 0.
            if s.is_finite() {
                out[y * w + x] = s;
            }
        }
    }
    out
}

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
