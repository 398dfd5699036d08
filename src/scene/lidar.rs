//! LiDAR scans and camera calibration: from a scan to a depth map for the image.
//!
//! Takes a scan (float32 little-endian `x, y, z, intensity` records in the LiDAR frame),
//! extrinsics and intrinsics in the calibration YAML of the paper's robot; produces the
//! projected points and a depth map (metres along the optical axis; nearest point per
//! pixel, holes filled from the nearest measured pixel within a small radius,
//! `INFINITY` elsewhere).
//!
//! Extrinsics files give a translation `T12.T1` (X, Y, Z in centimetres) and rotations
//! `T23.R1 … R4`, each either `{axis, alpha}` (degrees) or a 4×4 matrix. A LiDAR point `p`
//! goes to the camera frame as `R4 · R3 · R2 · R1 · (p − T1)`: the translation moves the
//! origin to the camera, then the rotations apply in file order. An `{axis, alpha}` step
//! turns the *frame* by `alpha` about `axis` (so `Y, 14` pitches the camera 14° down),
//! which turns points by `−alpha`; matrix steps map point coordinates as written.

use super::yaml::{parse_yaml, Yaml};
use super::Intrinsics;

/// Default hole-filling radius, pixels.
pub const DEFAULT_FILL_RADIUS: u32 = 3;
/// The largest hole-filling radius a manifest may ask for, pixels. The fill visits a
/// `(2r + 1)²` window per empty pixel: 16 takes about 1.4 s on a 960×540 image, 200 took
/// minutes. A scan that needs more is too sparse to densify this way.
pub const MAX_FILL_RADIUS: u32 = 16;
/// Points closer than this to the camera (metres, optical depth) are dropped: they are
/// the robot itself or behind the lens.
pub const MIN_DEPTH_M: f32 = 0.3;

/// One LiDAR return.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LidarPoint {
    pub xyz: [f32; 3],
    pub intensity: f32,
}

/// Parses a scan of 16-byte records.
pub fn parse_scan(bytes: &[u8]) -> Result<Vec<LidarPoint>, String> {
    if !bytes.len().is_multiple_of(16) {
        return Err(format!(
            "a scan is a sequence of 16-byte (x, y, z, intensity) float32 records, but the file has {} bytes",
            bytes.len()
        ));
    }
    let f = |c: &[u8]| f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    Ok(bytes
        .chunks_exact(16)
        .map(|r| LidarPoint {
            xyz: [f(&r[0..4]), f(&r[4..8]), f(&r[8..12])],
            intensity: f(&r[12..16]),
        })
        .filter(|p| p.xyz.iter().all(|v| v.is_finite()))
        .collect())
}

/// LiDAR frame → camera frame (camera: x right, y down, z forward).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extrinsics {
    /// The camera's origin in the LiDAR frame, metres.
    pub translation: [f32; 3],
    /// Row-major rotation applied after the translation.
    pub rotation: [[f32; 3]; 3],
}

impl Extrinsics {
    pub fn parse(text: &str) -> Result<Extrinsics, String> {
        let doc = parse_yaml(text)?;
        let t1 = doc
            .get("T12")
            .and_then(|t| t.get("T1"))
            .ok_or("missing `T12.T1` translation")?;
        let coord = |k: &str| {
            t1.get(k)
                .and_then(Yaml::as_f64)
                .ok_or_else(|| format!("`T12.T1.{k}` is missing or not a number"))
        };
        let translation = [
            (coord("X")? / 100.0) as f32,
            (coord("Y")? / 100.0) as f32,
            (coord("Z")? / 100.0) as f32,
        ];
        let Some(Yaml::Map(steps)) = doc.get("T23") else {
            return Err("missing `T23` rotations".into());
        };
        let mut rotation = IDENTITY;
        for (name, step) in steps {
            let r = rotation_of(step).map_err(|e| format!("`T23.{name}`: {e}"))?;
            rotation = matmul(&r, &rotation);
        }
        Ok(Extrinsics {
            translation,
            rotation,
        })
    }

    #[inline]
    pub fn to_camera(&self, p: [f32; 3]) -> [f32; 3] {
        let q = [
            p[0] - self.translation[0],
            p[1] - self.translation[1],
            p[2] - self.translation[2],
        ];
        let r = &self.rotation;
        [
            r[0][0] * q[0] + r[0][1] * q[1] + r[0][2] * q[2],
            r[1][0] * q[0] + r[1][1] * q[1] + r[1][2] * q[2],
            r[2][0] * q[0] + r[2][1] * q[1] + r[2][2] * q[2],
        ]
    }
}

/// Parses an intrinsics YAML (`camera_matrix` 3×3, optional `width`/`height`).
pub fn parse_intrinsics(text: &str) -> Result<(Intrinsics, Option<(u32, u32)>), String> {
    let doc = parse_yaml(text)?;
    let m = doc
        .get("camera_matrix")
        .and_then(Yaml::as_numbers)
        .ok_or("missing or malformed `camera_matrix`")?;
    if m.len() != 9 {
        return Err(format!(
            "`camera_matrix` has {} numbers, expected 9",
            m.len()
        ));
    }
    let k = Intrinsics {
        fx: m[0] as f32,
        fy: m[4] as f32,
        cx: m[2] as f32,
        cy: m[5] as f32,
    };
    let dim = |key: &str| doc.get(key).and_then(Yaml::as_f64).map(|v| v as u32);
    Ok((k, dim("width").zip(dim("height"))))
}

/// A projected point: pixel coordinates and optical depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projected {
    pub u: f32,
    pub v: f32,
    pub depth: f32,
    /// Index into the scan.
    pub index: usize,
}

/// The scan's points that land inside a `width × height` image.
pub fn project(
    points: &[LidarPoint],
    ext: &Extrinsics,
    k: &Intrinsics,
    width: u32,
    height: u32,
) -> Vec<Projected> {
    points
        .iter()
        .enumerate()
        .filter_map(|(index, p)| {
            let c = ext.to_camera(p.xyz);
            if c[2] < MIN_DEPTH_M {
                return None;
            }
            let u = k.fx * c[0] / c[2] + k.cx;
            let v = k.fy * c[1] / c[2] + k.cy;
            let inside =
                u >= -0.5 && v >= -0.5 && u < width as f32 - 0.5 && v < height as f32 - 0.5;
            inside.then_some(Projected {
                u,
                v,
                depth: c[2],
                index,
            })
        })
        .collect()
}

/// A depth map from a scan: the nearest point per pixel, then each empty pixel takes the
/// value of the nearest measured pixel within `radius` (Chebyshev window, Euclidean
/// choice; ties go to the nearer depth). Row-major, `INFINITY` where nothing is near.
pub fn depth_map(
    points: &[LidarPoint],
    ext: &Extrinsics,
    k: &Intrinsics,
    width: u32,
    height: u32,
    radius: u32,
) -> Vec<f32> {
    let (w, h) = (width as usize, height as usize);
    let mut sparse = vec![f32::INFINITY; w * h];
    for p in project(points, ext, k, width, height) {
        let (x, y) = (p.u.round() as usize, p.v.round() as usize);
        let slot = &mut sparse[y.min(h - 1) * w + x.min(w - 1)];
        *slot = slot.min(p.depth);
    }
    if radius == 0 {
        return sparse;
    }
    let r = radius as isize;
    let mut dense = sparse.clone();
    for y in 0..h {
        for x in 0..w {
            if sparse[y * w + x].is_finite() {
                continue;
            }
            let mut best = (isize::MAX, f32::INFINITY);
            for dy in -r..=r {
                let yy = y as isize + dy;
                if yy < 0 || yy >= h as isize {
                    continue;
                }
                for dx in -r..=r {
                    let xx = x as isize + dx;
                    if xx < 0 || xx >= w as isize {
                        continue;
                    }
                    let d = sparse[yy as usize * w + xx as usize];
                    let dist = dx * dx + dy * dy;
                    if d.is_finite() && (dist < best.0 || (dist == best.0 && d < best.1)) {
                        best = (dist, d);
                    }
                }
            }
            dense[y * w + x] = best.1;
        }
    }
    dense
}

const IDENTITY: [[f32; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

fn rotation_of(step: &Yaml) -> Result<[[f32; 3]; 3], String> {
    if let Some(numbers) = step.as_numbers() {
        if numbers.len() != 16 {
            return Err(format!(
                "a matrix step needs 4×4 numbers, found {}",
                numbers.len()
            ));
        }
        let mut r = IDENTITY;
        for (i, row) in r.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = numbers[i * 4 + j] as f32;
            }
        }
        return Ok(r);
    }
    let axis = step
        .get("axis")
        .and_then(Yaml::as_str)
        .ok_or("missing `axis`")?;
    let alpha = step
        .get("alpha")
        .and_then(Yaml::as_f64)
        .ok_or("missing or non-numeric `alpha`")?;
    // The angles rotate the *frame*; points therefore turn the opposite way.
    let (s, c) = (-alpha as f32).to_radians().sin_cos();
    match axis {
        "X" | "x" => Ok([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]),
        "Y" | "y" => Ok([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]),
        "Z" | "z" => Ok([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]),
        other => Err(format!(
            "unknown rotation axis `{other}` (expected X, Y or Z)"
        )),
    }
}

fn matmul(a: &[[f32; 3]; 3], b: &[[f32; 3]; 3]) -> [[f32; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            *cell = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}
