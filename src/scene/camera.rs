//! The pinhole camera and its pose over a flat ground plane.
//!
//! Frames (all right-handed, metres):
//! - **camera**: x right, y down, z forward along the optical axis (OpenCV). Pixel `(u, v)`
//!   (column, row; integer coordinates at pixel centres) has the ray
//!   `((u - cx)/fx, (v - cy)/fy, 1)`, so a depth `d` (distance along the optical axis) gives
//!   the camera point `d · ray`.
//! - **ground** (the paper's "map frame"): origin on the ground directly below the camera,
//!   X forward (the optical axis projected on the ground), Y to the left, Z up. The camera
//!   sits at `(0, 0, height)`.
//!
//! The pose is `height` above the ground, `pitch` in degrees (positive looks down) and
//! `roll` in degrees about the optical axis (positive turns the image clockwise as seen by
//! the camera, i.e. the ground appears tilted counter-clockwise).

/// Focal lengths and principal point in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    pub fx: f32,
    pub fy: f32,
    pub cx: f32,
    pub cy: f32,
}

/// Where the camera is over the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub height: f32,
    pub pitch_deg: f32,
    pub roll_deg: f32,
}

/// A camera with its rotation precomputed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub intrinsics: Intrinsics,
    pub pose: Pose,
    /// Camera → ground rotation, row-major.
    rot: [[f32; 3]; 3],
}

/// Rays whose downward component is smaller than this never meet the ground in practice
/// (they would hit it kilometres away); they count as above the horizon.
const MIN_DOWNWARD: f32 = 1e-6;

impl Camera {
    pub fn new(intrinsics: Intrinsics, pose: Pose) -> Camera {
        let (sp, cp) = pose.pitch_deg.to_radians().sin_cos();
        let (sr, cr) = pose.roll_deg.to_radians().sin_cos();
        // Roll about the optical axis, in camera coordinates.
        let roll = [[cr, -sr, 0.0], [sr, cr, 0.0], [0.0, 0.0, 1.0]];
        // Axis swap: camera (x right, y down, z fwd) → ground (X fwd, Y left, Z up).
        let swap = [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]];
        // Pitch about the ground's Y axis; positive pitch turns forward (1,0,0) downward.
        let pitch = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]];
        let rot = matmul(&pitch, &matmul(&swap, &roll));
        Camera {
            intrinsics,
            pose,
            rot,
        }
    }

    /// The camera → ground rotation, row-major (its transpose maps ground to camera).
    pub fn rotation(&self) -> [[f32; 3]; 3] {
        self.rot
    }

    /// Rotates a ground-frame vector into the camera frame (no translation).
    #[inline]
    pub fn rotate_to_camera(&self, g: [f32; 3]) -> [f32; 3] {
        let r = &self.rot;
        [
            r[0][0] * g[0] + r[1][0] * g[1] + r[2][0] * g[2],
            r[0][1] * g[0] + r[1][1] * g[1] + r[2][1] * g[2],
            r[0][2] * g[0] + r[1][2] * g[1] + r[2][2] * g[2],
        ]
    }

    /// The un-normalised camera ray of a pixel (its z component is 1).
    #[inline]
    pub fn ray_camera(&self, u: f32, v: f32) -> [f32; 3] {
        let k = &self.intrinsics;
        [(u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0]
    }

    /// The ground-frame direction of a pixel's ray (un-normalised; its camera z is 1, so
    /// the ray parameter is the optical depth).
    #[inline]
    pub fn ray_ground(&self, u: f32, v: f32) -> [f32; 3] {
        self.rotate_to_ground(self.ray_camera(u, v))
    }

    /// Rotates a camera-frame vector into the ground frame (no translation).
    #[inline]
    pub fn rotate_to_ground(&self, p: [f32; 3]) -> [f32; 3] {
        let r = &self.rot;
        [
            r[0][0] * p[0] + r[0][1] * p[1] + r[0][2] * p[2],
            r[1][0] * p[0] + r[1][1] * p[1] + r[1][2] * p[2],
            r[2][0] * p[0] + r[2][1] * p[1] + r[2][2] * p[2],
        ]
    }

    /// The ground-frame point seen at pixel `(u, v)` at optical depth `depth`.
    #[inline]
    pub fn point_at_depth(&self, u: f32, v: f32, depth: f32) -> [f32; 3] {
        let r = self.ray_camera(u, v);
        let g = self.rotate_to_ground([r[0] * depth, r[1] * depth, depth]);
        [g[0], g[1], g[2] + self.pose.height]
    }

    /// Where the pixel's ray meets the flat ground: `(X, Y, optical depth)`, or `None` when
    /// the ray points at or above the horizon.
    #[inline]
    pub fn ground_hit(&self, u: f32, v: f32) -> Option<[f32; 3]> {
        let d = self.rotate_to_ground(self.ray_camera(u, v));
        if d[2] > -MIN_DOWNWARD {
            return None;
        }
        // The ray has z = 1 in the camera frame, so the scale t is the optical depth.
        let t = self.pose.height / -d[2];
        Some([t * d[0], t * d[1], t])
    }

    /// Projects a ground-frame point into the image: `(u, v, optical depth)`, or `None`
    /// when it is behind the camera.
    #[inline]
    pub fn project(&self, p: [f32; 3]) -> Option<[f32; 3]> {
        let q = [p[0], p[1], p[2] - self.pose.height];
        let r = &self.rot;
        // Ground → camera is the transpose.
        let c = [
            r[0][0] * q[0] + r[1][0] * q[1] + r[2][0] * q[2],
            r[0][1] * q[0] + r[1][1] * q[1] + r[2][1] * q[2],
            r[0][2] * q[0] + r[1][2] * q[1] + r[2][2] * q[2],
        ];
        if c[2] <= 1e-4 {
            return None;
        }
        let k = &self.intrinsics;
        Some([k.fx * c[0] / c[2] + k.cx, k.fy * c[1] / c[2] + k.cy, c[2]])
    }

    /// The image row of the horizon at column `u` (where rays become parallel to the
    /// ground), or `None` when the camera looks straight down or up.
    pub fn horizon_row(&self, u: f32) -> Option<f32> {
        // Solve rot[2] · ((u-cx)/fx, (v-cy)/fy, 1) = 0 for v.
        let k = &self.intrinsics;
        let r = &self.rot[2];
        if r[1].abs() < 1e-9 {
            return None;
        }
        let a = (u - k.cx) / k.fx;
        Some(k.cy - k.fy * (r[0] * a + r[2]) / r[1])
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
