//! Cameras: they turn a position on the film (and, for a camera with a lens, a
//! position on the lens) into a primary ray.

use rt_math::{DVec2, DVec3, Ray};

/// A camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Camera {
    /// The original program's camera: eye at the origin looking down `-z`, `+x` right,
    /// `+y` up. The smaller image dimension spans a field of view of
    /// `2 atan(1 / (2 zoom))`; a larger zoom magnifies.
    Zoom {
        /// The magnification, positive.
        zoom: f64,
    },
    /// A pinhole camera placed by eye, target and up vector.
    LookAt(LookAt),
    /// A camera with a thin lens: depth of field.
    ThinLens(ThinLens),
}

/// A pinhole camera at `eye` looking at `target`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LookAt {
    /// The eye point.
    pub eye: DVec3,
    /// The point seen at the centre of the image.
    pub target: DVec3,
    /// Which way is up; must not be parallel to `target - eye`.
    pub up: DVec3,
    /// Vertical field of view in degrees, in `(0, 180)`.
    pub vfov_degrees: f64,
}

/// A thin-lens camera (Cook, Porter, Carpenter, "Distributed Ray Tracing", SIGGRAPH
/// 1984; Pharr, Jakob, Humphreys, pbrt-v4, 5.2.3): the pinhole camera `view` with a
/// round lens of `aperture_radius` at the eye. Points on the plane facing the camera at
/// `focus_distance` (measured along the view direction) are sharp; nearer and farther
/// ones blur. With a zero aperture it is exactly the pinhole camera `view`.
///
/// The ray for film position `f` and lens position `(u, v)` in the unit disc starts at
/// `eye + aperture_radius (u right + v up)` and passes through the point
/// `eye + focus_distance * d(f)` where the pinhole ray `d(f)` (whose component along
/// the view direction is 1) meets the plane of focus.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinLens {
    /// Eye (the lens centre), target, up and field of view.
    pub view: LookAt,
    /// The lens radius in scene units, `>= 0`.
    pub aperture_radius: f64,
    /// Distance from the eye to the plane in focus along the view direction, `> 0`.
    pub focus_distance: f64,
}

impl LookAt {
    /// The camera's frame: unit forward, right and up vectors and the tangent of
    /// half the vertical field of view, which every ray of the camera shares.
    fn basis(&self) -> Basis {
        let forward = (self.target - self.eye).normalize();
        let right = forward.cross(self.up).normalize();
        let up = right.cross(forward);
        let half_h = (0.5 * self.vfov_degrees.to_radians()).tan();
        Basis {
            forward,
            right,
            up,
            half_h,
        }
    }

    /// The pinhole ray's direction through film position `(fx, fy)` (its component
    /// along the view direction is 1), and the camera's unit right and up vectors.
    fn direction(&self, fx: f64, fy: f64, w: f64, h: f64) -> (DVec3, DVec3, DVec3) {
        self.basis().direction(fx, fy, w, h)
    }
}

/// What every ray of a look-at camera shares ([`LookAt::basis`]).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Basis {
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    half_h: f64,
}

impl Basis {
    /// [`LookAt::direction`] in this frame: the same arithmetic in the same order,
    /// so the same bits.
    #[inline]
    fn direction(&self, fx: f64, fy: f64, w: f64, h: f64) -> (DVec3, DVec3, DVec3) {
        let x = (2.0 * fx / w - 1.0) * self.half_h * (w / h);
        let y = (1.0 - 2.0 * fy / h) * self.half_h;
        (
            self.forward + x * self.right + y * self.up,
            self.right,
            self.up,
        )
    }
}

/// A camera with what all its rays share worked out once for an image size (the
/// look-at camera's frame and field of view: two normalisations, two cross products
/// and a tangent a ray), giving exactly the rays of [`Camera::ray`] and
/// [`Camera::ray_through_lens`], faster. The renderer makes one per render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraRays {
    camera: Camera,
    basis: Option<Basis>,
    width: u32,
    height: u32,
}

impl CameraRays {
    /// The rays of `camera` for a `width` x `height` image.
    pub fn new(camera: &Camera, width: u32, height: u32) -> Self {
        let basis = match camera {
            Camera::Zoom { .. } => None,
            Camera::LookAt(c) | Camera::ThinLens(ThinLens { view: c, .. }) => Some(c.basis()),
        };
        Self {
            camera: *camera,
            basis,
            width,
            height,
        }
    }

    /// [`Camera::ray`] for this image size: the same ray, bit for bit.
    #[inline]
    pub fn ray(&self, fx: f64, fy: f64) -> Ray {
        match (&self.camera, &self.basis) {
            (Camera::LookAt(c) | Camera::ThinLens(ThinLens { view: c, .. }), Some(b)) => {
                let (w, h) = (f64::from(self.width), f64::from(self.height));
                Ray::new(c.eye, b.direction(fx, fy, w, h).0)
            }
            (camera, _) => camera.ray(fx, fy, self.width, self.height),
        }
    }

    /// [`Camera::ray_through_lens`] for this image size: the same ray, bit for bit.
    #[inline]
    pub fn ray_through_lens(&self, fx: f64, fy: f64, lens: DVec2) -> Ray {
        match (&self.camera, &self.basis) {
            (Camera::ThinLens(c), Some(b)) if c.aperture_radius != 0.0 => {
                let (w, h) = (f64::from(self.width), f64::from(self.height));
                lens_ray(c, b.direction(fx, fy, w, h), lens)
            }
            _ => self.ray(fx, fy),
        }
    }

    /// [`Camera::corner_ray`] for this image size: the same ray, bit for bit.
    #[inline]
    pub fn corner_ray(&self, si: u64, sj: u64, aa: u32) -> Ray {
        match self.camera {
            Camera::Zoom { .. } => self.camera.corner_ray(si, sj, self.width, self.height, aa),
            _ => {
                let step = f64::from(aa.max(1));
                self.ray(si as f64 / step, sj as f64 / step)
            }
        }
    }
}

/// The thin-lens ray through lens position `lens` for the pinhole direction `dir`
/// with the camera's `right` and `up` vectors (see [`ThinLens`]).
#[inline]
fn lens_ray(c: &ThinLens, (dir, right, up): (DVec3, DVec3, DVec3), lens: DVec2) -> Ray {
    let focus = c.view.eye + c.focus_distance * dir;
    let origin = c.view.eye + c.aperture_radius * (lens.x * right + lens.y * up);
    Ray::new(origin, focus - origin)
}

impl Camera {
    /// The primary ray through film position `(fx, fy)`, measured in pixels from the
    /// top-left corner of a `width` x `height` image (so `(0.5, 0.5)` is the centre of
    /// the top-left pixel). A thin-lens camera gives the ray through its lens centre.
    #[inline]
    pub fn ray(&self, fx: f64, fy: f64, width: u32, height: u32) -> Ray {
        let (w, h) = (f64::from(width), f64::from(height));
        match self {
            Camera::Zoom { zoom } => {
                let span = w.min(h);
                let x = (fx - 0.5 * w) / span;
                let y = (0.5 * h - fy) / span;
                Ray::new(DVec3::ZERO, DVec3::new(x, y, -zoom))
            }
            Camera::LookAt(c) | Camera::ThinLens(ThinLens { view: c, .. }) => {
                Ray::new(c.eye, c.direction(fx, fy, w, h).0)
            }
        }
    }

    /// The primary ray through film position `(fx, fy)` and lens position `lens` (a
    /// point of the unit disc, scaled by the aperture radius). Cameras without a lens,
    /// and a thin lens with zero aperture, ignore `lens` and give [`Camera::ray`]
    /// exactly.
    pub fn ray_through_lens(&self, fx: f64, fy: f64, lens: DVec2, width: u32, height: u32) -> Ray {
        match self {
            Camera::ThinLens(c) if c.aperture_radius != 0.0 => {
                let (w, h) = (f64::from(width), f64::from(height));
                lens_ray(c, c.view.direction(fx, fy, w, h), lens)
            }
            _ => self.ray(fx, fy, width, height),
        }
    }

    /// The primary ray of sample `(si, sj)` of an image of `width` x `height` pixels
    /// of `aa` x `aa` samples, counted in samples from the top-left, placed as the
    /// original program places it ([`crate::Compat::Original`]): at the top-left corner
    /// of its sub-pixel.
    ///
    /// For the zoom camera this is the original's own formula (its `SaveImage`):
    /// direction `((si - W aa / 2) / Z, (H aa / 2 - sj) / Z, -1)` with
    /// `Z = aa zoom min(W, H)`, from the origin; every term is exact up to the two
    /// divisions, so the middle column (`si = W aa / 2`) has `x = 0` exactly. Other
    /// cameras take the film position `(si / aa, sj / aa)` through [`Camera::ray`]
    /// (the lens centre of a thin lens).
    pub fn corner_ray(&self, si: u64, sj: u64, width: u32, height: u32, aa: u32) -> Ray {
        let aa = aa.max(1);
        match *self {
            Camera::Zoom { zoom } => {
                let (wide, high) = (
                    f64::from(width) * f64::from(aa),
                    f64::from(height) * f64::from(aa),
                );
                let large_zoom = f64::from(aa) * zoom * f64::from(width.min(height));
                // Sample counts stay far below 2^53, where `as f64` is exact.
                let x = (si as f64 - wide / 2.0) / large_zoom;
                let y = (high / 2.0 - sj as f64) / large_zoom;
                Ray::new(DVec3::ZERO, DVec3::new(x, y, -1.0))
            }
            _ => {
                let step = f64::from(aa);
                self.ray(si as f64 / step, sj as f64 / step, width, height)
            }
        }
    }

    /// True if rays depend on the lens position (a thin lens with a non-zero
    /// aperture), so that the renderer must pair samples with lens positions.
    pub fn has_aperture(&self) -> bool {
        matches!(self, Camera::ThinLens(c) if c.aperture_radius != 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shared-frame rays are the camera's own, bit for bit, for every kind.
    #[test]
    fn camera_rays_are_the_camera_s_rays() {
        let view = LookAt {
            eye: DVec3::new(1.0, 2.0, 3.0),
            target: DVec3::new(-0.3, 0.1, -4.0),
            up: DVec3::new(0.1, 1.0, 0.0),
            vfov_degrees: 47.0,
        };
        let cameras = [
            Camera::Zoom { zoom: 1.3 },
            Camera::LookAt(view),
            Camera::ThinLens(ThinLens {
                view,
                aperture_radius: 0.2,
                focus_distance: 5.5,
            }),
        ];
        let (w, h) = (37, 23);
        for camera in cameras {
            let rays = CameraRays::new(&camera, w, h);
            for (fx, fy) in [(0.5, 0.5), (18.25, 11.75), (36.9, 0.1)] {
                assert_eq!(rays.ray(fx, fy), camera.ray(fx, fy, w, h));
                let lens = DVec2::new(0.3, -0.6);
                assert_eq!(
                    rays.ray_through_lens(fx, fy, lens),
                    camera.ray_through_lens(fx, fy, lens, w, h)
                );
            }
            for (si, sj) in [(0, 0), (55, 31), (110, 68)] {
                assert_eq!(
                    rays.corner_ray(si, sj, 3),
                    camera.corner_ray(si, sj, w, h, 3)
                );
            }
        }
    }

    #[test]
    fn zoom_camera_spans_the_smaller_dimension() {
        let cam = Camera::Zoom { zoom: 2.0 };
        let centre = cam.ray(200.0, 100.0, 400, 200);
        assert_eq!(centre.dir, DVec3::new(0.0, 0.0, -2.0));
        // The top edge of the 200-pixel dimension is half a unit up at distance zoom.
        let top = cam.ray(200.0, 0.0, 400, 200);
        assert_eq!(top.dir, DVec3::new(0.0, 0.5, -2.0));
    }

    #[test]
    fn look_at_centre_and_edges() {
        let cam = Camera::LookAt(LookAt {
            eye: DVec3::new(0.0, 0.0, 10.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            vfov_degrees: 90.0,
        });
        let centre = cam.ray(50.0, 50.0, 100, 100);
        assert!((centre.dir.normalize() - DVec3::NEG_Z).length() < 1e-12);
        let top = cam.ray(50.0, 0.0, 100, 100).dir.normalize();
        assert!((top.angle_between(DVec3::NEG_Z).to_degrees() - 45.0).abs() < 1e-9);
        assert!(top.y > 0.0);
        let right = cam.ray(100.0, 50.0, 100, 100).dir;
        assert!(right.x > 0.0);
    }

    /// The original's sample directions, from its formula written out by hand: torus1's
    /// image (420 x 300 pixels, zoom 5.5, aa 2) has 840 x 600 samples and
    /// `Z = 2 * 5.5 * 300 = 3300`.
    #[test]
    fn corner_rays_follow_the_original_formula() {
        let cam = Camera::Zoom { zoom: 5.5 };
        let dir = |si, sj| cam.corner_ray(si, sj, 420, 300, 2).dir;
        assert_eq!(dir(0, 0), DVec3::new(-420.0 / 3300.0, 300.0 / 3300.0, -1.0));
        assert_eq!(
            dir(839, 599),
            DVec3::new(419.0 / 3300.0, -299.0 / 3300.0, -1.0)
        );
        // The middle column and row: exactly on the axes.
        assert_eq!(dir(420, 300), DVec3::new(0.0, 0.0, -1.0));
        assert_eq!(dir(420, 17).x, 0.0);
        assert_eq!(dir(3, 300).y, 0.0);
        // A sample sits at its sub-pixel's top-left corner: the same line of sight as
        // the film position (si / aa, sj / aa), half a sample from the sub-pixel's
        // centre.
        for (si, sj) in [(0, 0), (123, 456), (839, 599)] {
            let corner = dir(si, sj);
            let film = cam.ray(si as f64 / 2.0, sj as f64 / 2.0, 420, 300).dir;
            assert!(
                corner.cross(film).length() < 1e-15 * film.length(),
                "{si}, {sj}"
            );
        }
        // At aa = 1 the kaleidoscope's column 300 of 600 is x = 0 for every row.
        let kaleid = Camera::Zoom { zoom: 6.0 };
        for sj in 0..600 {
            assert_eq!(kaleid.corner_ray(300, sj, 600, 600, 1).dir.x, 0.0);
        }
    }
}
