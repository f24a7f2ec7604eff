//! Warnings: a scene that is valid but cannot be what its author meant (one that can
//! only render black), and the kinds of warning a front end adds (flags a render
//! ignores). Warnings never stop a build; a front end may make them errors.

use rt_geom::Aabb;
use rt_math::DVec3;
use rt_optics::{Camera, Scene};
use std::fmt;

/// What a [`Warning`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum WarningKind {
    /// The scene has no lights and a black background: every pixel is black.
    NoLights,
    /// No solid lies in front of the camera and the background is black: every pixel
    /// is black.
    NothingInFront,
    /// Frames of a scene without animation were asked for: each is the same image;
    /// or a shutter was given for motion blur, which then has nothing to blur.
    NoAnimation,
    /// A command-line flag has no effect on the output asked for (a tone map or an
    /// exposure for an EXR, which holds linear values).
    IgnoredFlag,
}

/// A problem that does not stop the render, in one line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Warning {
    /// What it is about.
    pub kind: WarningKind,
    /// What is wrong, in one line (starting with the file's name where it is about a
    /// file).
    pub message: String,
}

impl Warning {
    /// A warning of kind `kind`.
    pub fn new(kind: WarningKind, message: impl Into<String>) -> Self {
        Self {
            kind,
            message: message.into(),
        }
    }
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// The warnings about the built scene `scene` of the file `name`.
pub(crate) fn of_scene(scene: &Scene, name: &str) -> Vec<Warning> {
    if scene.background != DVec3::ZERO || scene.environment.is_some() {
        return Vec::new();
    }
    if scene.lights.is_empty() {
        return vec![Warning::new(
            WarningKind::NoLights,
            format!(
                "{name}: the scene has no lights and a black background: every pixel will be black (add a [[lights]] entry)"
            ),
        )];
    }
    if !anything_in_front(scene) {
        return vec![Warning::new(
            WarningKind::NothingInFront,
            format!(
                "{name}: no solid is in front of the camera and the background is black: every pixel will be black"
            ),
        )];
    }
    Vec::new()
}

/// Whether some solid may be seen: whether the box around the solids reaches into
/// the half-space in front of the camera's eye (an unbounded solid always may).
fn anything_in_front(scene: &Scene) -> bool {
    if scene.geometry.is_empty() {
        return false;
    }
    let (eye, forward) = match scene.camera {
        Camera::Zoom { .. } => (DVec3::ZERO, DVec3::NEG_Z),
        Camera::LookAt(view) => (view.eye, view.target - view.eye),
        Camera::ThinLens(lens) => (lens.view.eye, lens.view.target - lens.view.eye),
    };
    reaches_in_front(scene.geometry.bounds(), eye, forward)
}

/// Whether `bounds` reaches past the plane through `eye` facing `forward`.
fn reaches_in_front(bounds: Aabb, eye: DVec3, forward: DVec3) -> bool {
    if !(bounds.min.is_finite() && bounds.max.is_finite()) {
        return true;
    }
    // The corner furthest along `forward`.
    let corner = DVec3::select(forward.cmpge(DVec3::ZERO), bounds.max, bounds.min);
    (corner - eye).dot(forward) > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_behind_the_eye_are_not_in_front() {
        let b = Aabb {
            min: DVec3::new(-1.0, -1.0, 1.0),
            max: DVec3::new(1.0, 1.0, 3.0),
        };
        assert!(!reaches_in_front(b, DVec3::ZERO, DVec3::NEG_Z));
        assert!(reaches_in_front(b, DVec3::ZERO, DVec3::Z));
        assert!(reaches_in_front(b, DVec3::new(0.0, 0.0, 5.0), DVec3::NEG_Z));
        let unbounded = Aabb {
            min: DVec3::splat(f64::NEG_INFINITY),
            max: DVec3::splat(f64::INFINITY),
        };
        assert!(reaches_in_front(unbounded, DVec3::ZERO, DVec3::NEG_Z));
    }
}
