//! Where the picture is taken from: a look-at camera with an orthographic or perspective
//! projection, fitted to a bounding box. It does not clip against a far plane.

use glam::DVec3;

/// How camera space maps to the image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Parallel projection. The image shows at least the rectangle of these half sizes (world
    /// units, around the target, across and up the view), at the largest scale that fits.
    Orthographic { half_width: f64, half_height: f64 },
    /// Central projection with this field of view, in degrees, across the smaller image side.
    Perspective { fov_deg: f64 },
}

/// A canonical viewing direction. `+z` is up except in `Top`, where `+y` is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum View {
    /// From the front-right-top corner `(+x, −y, +z)`, looking at the centre.
    Iso,
    /// From above, looking down `−z`.
    Top,
    /// From `−y`, looking along `+y`.
    Front,
    /// From `+x`, looking along `−x`.
    Side,
}

impl View {
    pub const ALL: [View; 4] = [View::Iso, View::Top, View::Front, View::Side];

    /// The direction the camera looks in (from the eye towards the target), unit length.
    pub fn direction(self) -> DVec3 {
        match self {
            View::Iso => DVec3::new(-1.0, 1.0, -1.0).normalize(),
            View::Top => DVec3::NEG_Z,
            View::Front => DVec3::Y,
            View::Side => DVec3::NEG_X,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            View::Iso => "iso",
            View::Top => "top",
            View::Front => "front",
            View::Side => "side",
        }
    }
}

/// A look-at camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: DVec3,
    pub target: DVec3,
    /// Roughly up in the image; need not be orthogonal to the view direction, only not parallel.
    pub up: DVec3,
    pub projection: Projection,
}

/// An orthonormal camera frame: `right`, `up`, `forward` (into the scene).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    pub eye: DVec3,
    pub right: DVec3,
    pub up: DVec3,
    pub forward: DVec3,
}

impl Frame {
    /// `(across, up, depth)` of `p` in camera space.
    pub fn local(&self, p: DVec3) -> DVec3 {
        let d = p - self.eye;
        DVec3::new(d.dot(self.right), d.dot(self.up), d.dot(self.forward))
    }
}

impl Camera {
    /// An orthographic camera looking along `view_direction` at the centre of `bbox`
    /// (`(min, max)`), showing all of it with a small margin. `+z` is up unless the view is
    /// (nearly) vertical, then `+y` is.
    pub fn fit(bbox: (DVec3, DVec3), view_direction: DVec3) -> Camera {
        let dir = view_direction.try_normalize().unwrap_or(View::Iso.direction());
        let up = if dir.cross(DVec3::Z).length() < 1e-3 { DVec3::Y } else { DVec3::Z };
        let (lo, hi) = bbox;
        let centre = 0.5 * (lo + hi);
        let radius = (0.5 * (hi - lo).length()).max(1e-9);
        let eye = centre - dir * (3.0 * radius);
        let frame = Camera { eye, target: centre, up, projection: Projection::Perspective { fov_deg: 1.0 } }
            .frame()
            .expect("fit builds a non-degenerate frame");
        let (mut hw, mut hh) = (0.0f64, 0.0f64);
        for k in 0..8 {
            let corner = DVec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            );
            let c = frame.local(corner);
            hw = hw.max(c.x.abs());
            hh = hh.max(c.y.abs());
        }
        let margin = 1.06;
        let floor = radius * 1e-3;
        Camera {
            eye,
            target: centre,
            up,
            projection: Projection::Orthographic {
                half_width: (hw * margin).max(floor),
                half_height: (hh * margin).max(floor),
            },
        }
    }

    /// [`Camera::fit`] for a canonical view.
    pub fn view(bbox: (DVec3, DVec3), view: View) -> Camera {
        Camera::fit(bbox, view.direction())
    }

    pub fn iso(bbox: (DVec3, DVec3)) -> Camera {
        Camera::view(bbox, View::Iso)
    }

    pub fn top(bbox: (DVec3, DVec3)) -> Camera {
        Camera::view(bbox, View::Top)
    }

    pub fn front(bbox: (DVec3, DVec3)) -> Camera {
        Camera::view(bbox, View::Front)
    }

    /// A perspective camera looking along `view_direction` at the centre of `bbox`, far enough
    /// that the box's bounding sphere fits in a field of view of `fov_deg`.
    pub fn fit_perspective(bbox: (DVec3, DVec3), view_direction: DVec3, fov_deg: f64) -> Camera {
        let ortho = Camera::fit(bbox, view_direction);
        let (lo, hi) = bbox;
        let radius = (0.5 * (hi - lo).length()).max(1e-9);
        let half = (fov_deg.clamp(1.0, 170.0) / 2.0).to_radians();
        let distance = 1.05 * radius / half.sin();
        let dir = (ortho.target - ortho.eye).normalize();
        Camera {
            eye: ortho.target - dir * distance,
            target: ortho.target,
            up: ortho.up,
            projection: Projection::Perspective { fov_deg },
        }
    }

    /// The camera's orthonormal frame, or why it has none.
    pub(crate) fn frame(&self) -> Result<Frame, String> {
        if !(self.eye.is_finite() && self.target.is_finite() && self.up.is_finite()) {
            return Err("eye, target and up must be finite".into());
        }
        let forward = (self.target - self.eye).try_normalize().ok_or("eye and target coincide")?;
        let right = forward
            .cross(self.up)
            .try_normalize()
            .filter(|_| forward.cross(self.up.normalize_or_zero()).length() > 1e-9)
            .ok_or("up is parallel to the view direction (or zero)")?;
        let up = right.cross(forward);
        Ok(Frame { eye: self.eye, right, up, forward })
    }
}
