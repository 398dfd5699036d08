//! The camera a perceived scene is written with: `[camera]` of perception.toml, command-line
//! overrides, and defaults for what neither gives.
//!
//! A photo carries no calibration, so any missing value gets a documented default and the
//! caller is told which ones were defaulted (the CLI prints them): distances in a scene
//! are only as right as its camera.

use crate::scene::{Intrinsics, Pose};

use super::config::CameraConfig;

/// Horizontal field of view used when neither `fx` nor `hfov_deg` is given.
pub const DEFAULT_HFOV_DEG: f32 = 60.0;
/// Camera height above the ground (metres) when none is given: a small robot's mast.
pub const DEFAULT_HEIGHT_M: f32 = 1.0;
/// Pitch when none is given: a level camera (the horizon in the middle row).
pub const DEFAULT_PITCH_DEG: f32 = 0.0;

/// The scene's camera and which of its values are defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedCamera {
    pub intrinsics: Intrinsics,
    pub pose: Pose,
    pub max_range: Option<f32>,
    /// Names of the values that came from defaults (`"focal length"`, `"height"`, `"pitch"`).
    pub defaulted: Vec<&'static str>,
}

/// Fills in `cfg` (already merged with any overrides) for an image of this size.
pub fn resolve(cfg: &CameraConfig, width: u32, height: u32) -> ResolvedCamera {
    let mut defaulted = Vec::new();
    let hfov = cfg.hfov_deg.unwrap_or(DEFAULT_HFOV_DEG);
    let from_fov = width as f32 / 2.0 / (hfov.to_radians() / 2.0).tan();
    let fx = cfg.fx.or(cfg.fy).unwrap_or_else(|| {
        if cfg.hfov_deg.is_none() {
            defaulted.push("focal length");
        }
        from_fov
    });
    let fy = cfg.fy.unwrap_or(fx);
    // Pixel centres have integer coordinates (see scene::camera), so the image centre is
    // at (w - 1) / 2.
    let cx = cfg.cx.unwrap_or((width as f32 - 1.0) / 2.0);
    let cy = cfg.cy.unwrap_or((height as f32 - 1.0) / 2.0);
    let h = cfg.height.unwrap_or_else(|| {
        defaulted.push("height");
        DEFAULT_HEIGHT_M
    });
    let pitch = cfg.pitch_deg.unwrap_or_else(|| {
        defaulted.push("pitch");
        DEFAULT_PITCH_DEG
    });
    ResolvedCamera {
        intrinsics: Intrinsics { fx, fy, cx, cy },
        pose: Pose {
            height: h,
            pitch_deg: pitch,
            roll_deg: cfg.roll_deg.unwrap_or(0.0),
        },
        max_range: cfg.max_range,
        defaulted,
    }
}

impl CameraConfig {
    /// `other`'s values where it has them, else ours.
    pub fn overridden_by(&self, other: &CameraConfig) -> CameraConfig {
        CameraConfig {
            fx: other.fx.or(self.fx),
            fy: other.fy.or(self.fy),
            cx: other.cx.or(self.cx),
            cy: other.cy.or(self.cy),
            hfov_deg: other.hfov_deg.or(self.hfov_deg),
            height: other.height.or(self.height),
            pitch_deg: other.pitch_deg.or(self.pitch_deg),
            roll_deg: other.roll_deg.or(self.roll_deg),
            max_range: other.max_range.or(self.max_range),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_reported() {
        let c = resolve(&CameraConfig::default(), 960, 540);
        assert_eq!(c.defaulted, vec!["focal length", "height", "pitch"]);
        assert!((c.intrinsics.fx - 831.4).abs() < 0.1, "{:?}", c.intrinsics);
        assert_eq!(c.intrinsics.cx, 479.5);
    }

    #[test]
    fn fov_and_overrides() {
        let base = CameraConfig {
            hfov_deg: Some(90.0),
            height: Some(2.0),
            ..Default::default()
        };
        let cli = CameraConfig {
            pitch_deg: Some(10.0),
            height: Some(1.5),
            ..Default::default()
        };
        let c = resolve(&base.overridden_by(&cli), 100, 50);
        assert!(c.defaulted.is_empty());
        assert!((c.intrinsics.fx - 50.0).abs() < 1e-3);
        assert_eq!((c.pose.height, c.pose.pitch_deg), (1.5, 10.0));
    }
}
