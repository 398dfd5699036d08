//! Rasterising a [`Layout`] through a camera: image, terrain and mark maps, object masks
//! and depth, all from the same rays so that they agree pixel for pixel.
//!
//! The ground is the flat plane `Z = 0`; every object is an upright plane, intersected
//! per pixel (so sizes and depths are perspective-correct) and cut out by its class's
//! silhouette; a depth buffer resolves occlusion between objects. Pixels showing an object
//! or the sky have terrain id 255 (unknown), as a segmentation model would leave them.

use std::collections::BTreeMap;

use image::{Rgb, RgbImage};

use super::layout::{mark, terrain, Class, Layout, Object};
use super::rng::hash2;
use crate::scene::Camera;

/// Everything the renderer produces, row-major `height × width`.
pub struct Rendered {
    pub image: RgbImage,
    pub terrain: Vec<u8>,
    pub marks: Vec<u8>,
    pub parking_lines: Vec<bool>,
    pub objects: BTreeMap<String, Vec<bool>>,
    pub depth: Vec<f32>,
}

/// Ground farther than this is drawn as sky: it would be a few pixels of haze anyway.
const GROUND_LIMIT_M: f32 = 400.0;
const SKY_HORIZON: [f32; 3] = [196.0, 214.0, 232.0];
const SKY_TOP: [f32; 3] = [92.0, 142.0, 212.0];

pub fn render(layout: &Layout, cam: &Camera, width: u32, height: u32, seed: u64) -> Rendered {
    let (w, h) = (width as usize, height as usize);
    let n = w * h;
    let mut image = RgbImage::new(width, height);
    let mut terrain_map = vec![terrain::UNKNOWN; n];
    let mut marks = vec![mark::NONE; n];
    let mut depth = vec![f32::INFINITY; n];
    let cam_h = cam.pose.height;

    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let d = cam.rotate_to_ground(cam.ray_camera(x as f32, y as f32));
            let colour = if d[2] < -1e-6 && cam_h / -d[2] < GROUND_LIMIT_M {
                let t = cam_h / -d[2];
                let (gx, gy) = (t * d[0], t * d[1]);
                let (id, m) = layout.terrain_at(gx, gy);
                terrain_map[i] = id;
                marks[i] = m;
                depth[i] = t;
                haze(ground_colour(id, m, gx, gy, seed), t)
            } else {
                sky_colour(cam, x as f32, y as f32, height as f32)
            };
            image.put_pixel(x as u32, y as u32, to_rgb(colour));
        }
    }

    // Objects, with a depth buffer of their own (the ground never hides an upright object
    // standing on it: the ray meets the object's plane above the ground first).
    let mut owner = vec![u16::MAX; n];
    let mut zbuf = vec![f32::INFINITY; n];
    for (index, obj) in layout.objects.iter().enumerate() {
        let (x0, x1, y0, y1) = screen_box(obj, cam, w, h);
        let nb = obj.normal[0] * obj.base[0] + obj.normal[1] * obj.base[1];
        let lateral = [-obj.normal[1], obj.normal[0]];
        for y in y0..y1 {
            for x in x0..x1 {
                let d = cam.rotate_to_ground(cam.ray_camera(x as f32, y as f32));
                let denom = obj.normal[0] * d[0] + obj.normal[1] * d[1];
                if denom.abs() < 1e-9 {
                    continue;
                }
                let t = nb / denom;
                let i = y * w + x;
                if t <= 0.0 || t >= zbuf[i] {
                    continue;
                }
                let p = [t * d[0], t * d[1], cam_h + t * d[2]];
                let s = (p[0] - obj.base[0]) * lateral[0] + (p[1] - obj.base[1]) * lateral[1];
                if p[2] < 0.0 || p[2] > obj.height || s.abs() > obj.width / 2.0 {
                    continue;
                }
                if let Some(c) = object_colour(obj, s, p[2], seed ^ index as u64) {
                    zbuf[i] = t;
                    owner[i] = index as u16;
                    depth[i] = t;
                    terrain_map[i] = terrain::UNKNOWN;
                    marks[i] = mark::NONE;
                    image.put_pixel(x as u32, y as u32, to_rgb(haze(c, t)));
                }
            }
        }
    }

    let mut objects: BTreeMap<String, Vec<bool>> = Class::ALL
        .iter()
        .map(|c| (c.name().to_string(), vec![false; n]))
        .collect();
    for (i, &o) in owner.iter().enumerate() {
        if let Some(obj) = layout.objects.get(o as usize) {
            if let Some(mask) = objects.get_mut(obj.class.name()) {
                mask[i] = true;
            }
        }
    }
    let parking_lines = marks.iter().map(|&m| m == mark::PARKING_LINE).collect();
    Rendered {
        image,
        terrain: terrain_map,
        marks,
        parking_lines,
        objects,
        depth,
    }
}

/// The object's pixel bounding box; the whole image when a corner is behind the camera.
fn screen_box(obj: &Object, cam: &Camera, w: usize, h: usize) -> (usize, usize, usize, usize) {
    let lat = [-obj.normal[1], obj.normal[0]];
    let half = obj.width / 2.0;
    let mut b = (
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::INFINITY,
        f32::NEG_INFINITY,
    );
    for (side, z) in [
        (-half, 0.0),
        (half, 0.0),
        (-half, obj.height),
        (half, obj.height),
    ] {
        let p = [obj.base[0] + side * lat[0], obj.base[1] + side * lat[1], z];
        match cam.project(p) {
            Some([u, v, _]) => {
                b = (b.0.min(u), b.1.max(u), b.2.min(v), b.3.max(v));
            }
            None => return (0, w, 0, h),
        }
    }
    let clamp = |v: f32, hi: usize| (v.max(0.0) as usize).min(hi);
    (
        clamp(b.0.floor(), w),
        clamp(b.1.ceil() + 1.0, w),
        clamp(b.2.floor(), h),
        clamp(b.3.ceil() + 1.0, h),
    )
}

fn to_rgb(c: [f32; 3]) -> Rgb<u8> {
    Rgb([
        c[0].clamp(0.0, 255.0) as u8,
        c[1].clamp(0.0, 255.0) as u8,
        c[2].clamp(0.0, 255.0) as u8,
    ])
}

fn scale(c: [f32; 3], k: f32) -> [f32; 3] {
    [c[0] * k, c[1] * k, c[2] * k]
}

fn mix(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
    ]
}

/// Aerial perspective: far things fade toward the horizon's colour.
fn haze(c: [f32; 3], distance: f32) -> [f32; 3] {
    mix(c, SKY_HORIZON, 1.0 - (-distance / 150.0).exp())
}

fn sky_colour(cam: &Camera, u: f32, v: f32, height: f32) -> [f32; 3] {
    let horizon = cam.horizon_row(u).unwrap_or(height / 2.0).max(1.0);
    let t = ((horizon - v) / horizon).clamp(0.0, 1.0);
    mix(SKY_HORIZON, SKY_TOP, t.sqrt())
}

fn grain(seed: u64, x: f32, y: f32, cells_per_m: f32) -> f32 {
    hash2(
        seed,
        (x * cells_per_m).floor() as i64,
        (y * cells_per_m).floor() as i64,
    ) - 0.5
}

fn ground_colour(id: u8, m: u8, x: f32, y: f32, seed: u64) -> [f32; 3] {
    let fine = grain(seed, x, y, 20.0);
    match id {
        terrain::SIDEWALK => {
            let joint = x.rem_euclid(1.5) < 0.04 || y.rem_euclid(1.5) < 0.04;
            let c = [182.0, 180.0, 174.0];
            if joint {
                scale(c, 0.75)
            } else {
                scale(c, 1.0 + 0.08 * fine)
            }
        }
        terrain::ROAD => match m {
            mark::LANE_LINE => [228.0, 208.0, 110.0],
            mark::PARKING_LINE => [235.0, 235.0, 230.0],
            _ => scale([72.0, 72.0, 78.0], 1.0 + 0.15 * fine),
        },
        terrain::SPEEDWAY => scale([150.0, 82.0, 70.0], 1.0 + 0.1 * fine),
        terrain::GRASS => {
            let coarse = grain(seed ^ 7, x, y, 2.0);
            scale([72.0, 128.0, 52.0], 1.0 + 0.25 * fine + 0.15 * coarse)
        }
        terrain::TILES => {
            let checker = ((x / 0.5).floor() as i64 + (y / 0.5).floor() as i64).rem_euclid(2) == 0;
            let c = if checker {
                [204.0, 192.0, 170.0]
            } else {
                [168.0, 158.0, 142.0]
            };
            scale(c, 1.0 + 0.05 * fine)
        }
        terrain::BRICKS => {
            let row = (y / 0.1).floor();
            let offset = if (row as i64).rem_euclid(2) == 0 {
                0.0
            } else {
                0.1
            };
            let mortar = y.rem_euclid(0.1) < 0.012 || (x + offset).rem_euclid(0.2) < 0.012;
            if mortar {
                [188.0, 180.0, 168.0]
            } else {
                scale([158.0, 78.0, 58.0], 1.0 + 0.12 * fine)
            }
        }
        _ => [128.0, 128.0, 128.0],
    }
}

/// The class's silhouette and colour at lateral offset `s` and height `z` (metres), or
/// `None` outside the silhouette.
fn object_colour(obj: &Object, s: f32, z: f32, seed: u64) -> Option<[f32; 3]> {
    let (w, h, a) = (obj.width, obj.height, s.abs());
    let fine = grain(seed, s, z, 25.0);
    let shade = 0.8 + 0.2 * (z / h);
    let c = match obj.class {
        Class::Person => {
            let head = s * s + (z - (h - 0.12)).powi(2) < 0.11 * 0.11;
            let torso = a < 0.21 && z >= 0.85 && z < h - 0.22;
            let arms = (0.21..0.27).contains(&a) && (0.8..h - 0.3).contains(&z);
            let legs = z < 0.85 && a > 0.02 && a < 0.16;
            if head {
                [224.0, 182.0, 150.0]
            } else if torso || arms {
                hue(obj.tint, 0.65)
            } else if legs {
                [45.0, 50.0, 70.0]
            } else {
                return None;
            }
        }
        Class::Pole => {
            if z > h - 0.25 {
                [238.0, 236.0, 210.0]
            } else {
                scale([118.0, 122.0, 128.0], 0.8 + 0.4 * (0.5 - s / w))
            }
        }
        Class::Tree => {
            let cz = h * 0.64;
            let canopy =
                (s / (w / 2.0)).powi(2) + ((z - cz) / (h * 0.36)).powi(2) < 1.0 + 0.25 * fine;
            if canopy {
                scale([48.0, 104.0, 40.0], 1.0 + 0.5 * fine)
            } else if a < 0.15 && z < cz {
                [96.0, 66.0, 42.0]
            } else {
                return None;
            }
        }
        Class::Bush => {
            if (s / (w / 2.0)).powi(2) + (z / h).powi(2) < 1.0 + 0.3 * fine {
                scale([40.0, 86.0, 38.0], 1.0 + 0.5 * fine)
            } else {
                return None;
            }
        }
        Class::Car => {
            let cabin_half = w / 2.0 - 0.15 - 0.3 * ((z - 0.95) / 0.55);
            if z < 0.32 && a > w / 2.0 - 0.4 {
                [22.0, 22.0, 24.0]
            } else if (0.25..0.95).contains(&z) {
                if a > w / 2.0 - 0.2 && (0.68..0.8).contains(&z) {
                    [200.0, 30.0, 30.0]
                } else {
                    hue(obj.tint, 0.8)
                }
            } else if z >= 0.95 && a < cabin_half {
                if a < cabin_half - 0.08 && z < h - 0.08 {
                    [60.0, 78.0, 96.0]
                } else {
                    hue(obj.tint, 0.8)
                }
            } else {
                return None;
            }
        }
        Class::Barricade => {
            let board = (0.55..0.75).contains(&z) || (0.8..1.0).contains(&z);
            if board {
                if ((s + z) * 4.0).floor() as i64 % 2 == 0 {
                    [236.0, 118.0, 32.0]
                } else {
                    [240.0, 240.0, 236.0]
                }
            } else if a > w / 2.0 - 0.08 {
                [110.0, 110.0, 110.0]
            } else {
                return None;
            }
        }
        Class::Board => {
            if z >= 0.9 {
                let border = a > w / 2.0 - 0.05 || z > h - 0.05 || z < 0.95;
                if border {
                    [30.0, 60.0, 140.0]
                } else {
                    [240.0, 240.0, 235.0]
                }
            } else if (0.22..0.28).contains(&a) {
                [90.0, 90.0, 95.0]
            } else {
                return None;
            }
        }
        Class::Wall => {
            let in_bay = s.rem_euclid(3.0);
            let in_floor = z.rem_euclid(3.5);
            let window = z > 3.5 && (0.6..2.4).contains(&in_bay) && (1.0..2.8).contains(&in_floor);
            if window {
                mix([50.0, 70.0, 96.0], [150.0, 180.0, 210.0], in_floor / 3.5)
            } else {
                scale([214.0, 204.0, 182.0], 1.0 + 0.06 * fine)
            }
        }
        Class::Entrance => {
            let frame = a > w / 2.0 - 0.1 || z > h - 0.1 || a < 0.04;
            if frame {
                [60.0, 60.0, 64.0]
            } else {
                mix([36.0, 50.0, 66.0], [90.0, 120.0, 150.0], z / h)
            }
        }
        Class::Staircase => {
            let step = (z / 0.15).floor() as i64;
            if step % 2 == 0 {
                [170.0, 168.0, 162.0]
            } else {
                [130.0, 128.0, 124.0]
            }
        }
    };
    Some(scale(c, shade))
}

/// A saturated colour picked by `t` in `[0, 1)`, at brightness `v`.
fn hue(t: f32, v: f32) -> [f32; 3] {
    let k = |n: f32| {
        let x = (n + t * 6.0).rem_euclid(6.0);
        let f = (x.min(4.0 - x)).clamp(0.0, 1.0);
        255.0 * v * (1.0 - 0.7 * f)
    };
    [k(5.0), k(3.0), k(1.0)]
}
