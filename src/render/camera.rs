//! The two named views of an attempt, as MuJoCo free cameras aimed between the palm and the
//! object, and the pinhole projection they render with (for tests that check where things land).
//!
//! The hand approaches the object along world +Y (palm at −Y for side approaches, above it for
//! top-down ones). `front` looks back at the palm face from beyond the object (from +Y);
//! `side` looks across the approach from +X, showing hand and object in profile. Both look
//! down 20°.

use mujoco_rs::prelude::*;

use crate::geometry::{self, Vec3};

/// A named camera.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CameraView {
    /// Facing the palm, from beyond the object.
    Front,
    /// Across the approach direction, hand and object in profile.
    Side,
}

impl CameraView {
    pub const ALL: [CameraView; 2] = [CameraView::Front, CameraView::Side];

    pub fn name(self) -> &'static str {
        match self {
            CameraView::Front => "front",
            CameraView::Side => "side",
        }
    }

    fn azimuth_deg(self) -> f64 {
        match self {
            CameraView::Front => -90.0,
            CameraView::Side => 180.0,
        }
    }

    /// The view of a scene whose palm frame origin is at `palm` and object centre at `object`
    /// (world frame, m), for an object whose bounding box has diagonal `object_diagonal` (m).
    pub fn pose(self, palm: Vec3, object: Vec3, object_diagonal: f64) -> ViewPose {
        let separation = geometry::norm(geometry::sub(palm, object));
        ViewPose {
            lookat: geometry::scale(geometry::add(palm, object), 0.5),
            // Room for the hand (about 0.2 m from palm to finger tips) and the object.
            distance: 0.3 + 1.2 * separation + 1.2 * object_diagonal,
            azimuth_deg: self.azimuth_deg(),
            elevation_deg: ELEVATION_DEG,
        }
    }
}

/// How far the cameras look down (negative: from above).
const ELEVATION_DEG: f64 = -20.0;

/// A free camera's pose, in MuJoCo's terms (world frame, m and degrees).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewPose {
    pub lookat: Vec3,
    pub distance: f64,
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
}

impl ViewPose {
    /// The MuJoCo camera.
    pub fn camera(&self) -> MjvCamera {
        let mut camera = MjvCamera::default();
        camera.free();
        camera.lookat = self.lookat;
        camera.distance = self.distance;
        camera.azimuth = self.azimuth_deg;
        camera.elevation = self.elevation_deg;
        camera
    }

    /// Viewing direction, up and right unit vectors (MuJoCo's free-camera convention).
    fn frame(&self) -> (Vec3, Vec3, Vec3) {
        let (sa, ca) = self.azimuth_deg.to_radians().sin_cos();
        let (se, ce) = self.elevation_deg.to_radians().sin_cos();
        let forward = [ce * ca, ce * sa, se];
        let up = [-se * ca, -se * sa, ce];
        (forward, up, geometry::cross(forward, up))
    }

    /// The camera's position in the world.
    pub fn position(&self) -> Vec3 {
        let (forward, ..) = self.frame();
        geometry::sub(self.lookat, geometry::scale(forward, self.distance))
    }

    /// Where `point` lands in a `width` × `height` image rendered with vertical field of view
    /// `fovy_deg`: (column, row) from the top-left corner, or None behind the camera.
    pub fn project(&self, point: Vec3, fovy_deg: f64, width: u32, height: u32) -> Option<[f64; 2]> {
        let (forward, up, right) = self.frame();
        let v = geometry::sub(point, self.position());
        let depth = geometry::dot(v, forward);
        if depth <= 0.0 {
            return None;
        }
        let focal = 0.5 * f64::from(height) / (0.5 * fovy_deg.to_radians()).tan();
        Some([
            0.5 * f64::from(width) + focal * geometry::dot(v, right) / depth,
            0.5 * f64::from(height) - focal * geometry::dot(v, up) / depth,
        ])
    }
}
