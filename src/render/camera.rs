//! Orthographic cameras for the four views and the projection of world points onto the drawing plane.

use nalgebra::{Point3, Vector3};

use super::Point2;

/// Which way the workspace is seen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum View {
    /// From the front-right, above: the viewer toward (+1, -1, +1).
    Iso,
    /// From -Y looking toward +Y: x to the right, z up.
    Front,
    /// From above: x to the right, y up.
    Top,
    /// From +X looking toward -X: y to the right, z up.
    Side,
}

impl View {
    pub const ALL: [View; 4] = [View::Iso, View::Front, View::Top, View::Side];

    /// `iso`, `front`, `top`, `side`.
    pub fn name(self) -> &'static str {
        match self {
            View::Iso => "iso",
            View::Front => "front",
            View::Top => "top",
            View::Side => "side",
        }
    }

    pub fn from_name(s: &str) -> Option<View> {
        View::ALL.into_iter().find(|v| v.name() == s)
    }
}

impl std::fmt::Display for View {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// An orthographic camera: `toward` points from the scene to the viewer; `right` and `up`
/// span the drawing plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Camera {
    pub toward: Vector3<f64>,
    pub right: Vector3<f64>,
    pub up: Vector3<f64>,
}

impl Camera {
    pub fn new(view: View) -> Camera {
        let toward = match view {
            View::Iso => Vector3::new(1.0, -1.0, 1.0).normalize(),
            View::Front => Vector3::new(0.0, -1.0, 0.0),
            View::Top => Vector3::new(0.0, 0.0, 1.0),
            View::Side => Vector3::new(1.0, 0.0, 0.0),
        };
        let right = match view {
            View::Top => Vector3::x(),
            _ => Vector3::z().cross(&toward).normalize(),
        };
        let up = toward.cross(&right);
        Camera { toward, right, up }
    }

    /// Drawing-plane coordinates of a world point (y grows downward, as in SVG).
    pub fn project(&self, p: &Point3<f64>) -> Point2 {
        [self.right.dot(&p.coords), -self.up.dot(&p.coords)]
    }
}
