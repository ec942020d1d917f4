//! Axis-aligned rectangles given by their min/max corners (SI metres): the specimen or the
//! region in which pore centres are drawn.

use crate::error::{finite, DefectError, Result};
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// A closed axis-aligned rectangle with `min < max` on both axes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RectData")]
pub struct Rect {
    min: DVec2,
    max: DVec2,
}

/// Unvalidated serde form of [`Rect`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RectData {
    min: DVec2,
    max: DVec2,
}

impl TryFrom<RectData> for Rect {
    type Error = DefectError;
    fn try_from(d: RectData) -> Result<Rect> {
        Rect::new(d.min, d.max)
    }
}

impl Rect {
    /// The rectangle `[min.x, max.x] x [min.y, max.y]`; errors unless all coordinates are
    /// finite and `min < max` on both axes.
    pub fn new(min: DVec2, max: DVec2) -> Result<Rect> {
        finite("rect.min.x", min.x)?;
        finite("rect.min.y", min.y)?;
        finite("rect.max.x", max.x)?;
        finite("rect.max.y", max.y)?;
        if max.x - min.x <= 0.0 {
            return Err(DefectError::InvalidParameter {
                field: "rect.max.x",
                value: max.x,
                allowed: "> rect.min.x",
            });
        }
        if max.y - min.y <= 0.0 {
            return Err(DefectError::InvalidParameter {
                field: "rect.max.y",
                value: max.y,
                allowed: "> rect.min.y",
            });
        }
        Ok(Rect { min, max })
    }

    /// The rectangle `[0, width] x [0, height]`.
    pub fn from_size(width: f64, height: f64) -> Result<Rect> {
        Rect::new(DVec2::ZERO, DVec2::new(width, height))
    }

    /// Lower-left corner.
    pub fn min(&self) -> DVec2 {
        self.min
    }

    /// Upper-right corner.
    pub fn max(&self) -> DVec2 {
        self.max
    }

    /// Width (x extent).
    pub fn width(&self) -> f64 {
        self.max.x - self.min.x
    }

    /// Height (y extent).
    pub fn height(&self) -> f64 {
        self.max.y - self.min.y
    }

    /// Area `width * height`.
    pub fn area(&self) -> f64 {
        self.width() * self.height()
    }

    /// True if `point` lies in the closed rectangle.
    pub fn contains(&self, point: DVec2) -> bool {
        point.x >= self.min.x && point.x <= self.max.x && point.y >= self.min.y && point.y <= self.max.y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_field() {
        let e = Rect::new(DVec2::new(0.0, 0.0), DVec2::new(0.0, 1.0)).unwrap_err();
        assert!(matches!(e, DefectError::InvalidParameter { field: "rect.max.x", .. }), "{e}");
        let e = Rect::new(DVec2::new(0.0, f64::NAN), DVec2::new(1.0, 1.0)).unwrap_err();
        assert!(matches!(e, DefectError::InvalidParameter { field: "rect.min.y", .. }), "{e}");
        let r = Rect::from_size(2.0, 3.0).unwrap();
        assert_eq!((r.width(), r.height(), r.area()), (2.0, 3.0, 6.0));
        assert!(r.contains(DVec2::new(2.0, 0.0)) && !r.contains(DVec2::new(2.1, 0.0)));
    }
}
