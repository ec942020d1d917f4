//! The axis-aligned rectangle every crate uses for a specimen's box, a measuring region or a
//! placement domain. Re-exported at the crate root.

use crate::error::{CoreError, Result};
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// An axis-aligned rectangle `[min, max]` (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rect {
    /// Lower-left corner.
    pub min: DVec2,
    /// Upper-right corner.
    pub max: DVec2,
}

impl Rect {
    /// Rectangle from its corners (not checked; see [`Rect::try_new`]).
    pub fn new(min: DVec2, max: DVec2) -> Rect {
        Rect { min, max }
    }
    /// Rectangle from its corners; errors unless every coordinate is finite and
    /// `min < max` on both axes with a finite width and height.
    pub fn try_new(min: DVec2, max: DVec2) -> Result<Rect> {
        for (field, v) in
            [("rect.min.x", min.x), ("rect.min.y", min.y), ("rect.max.x", max.x), ("rect.max.y", max.y)]
        {
            if !v.is_finite() {
                return Err(CoreError::InvalidParameter { field, value: v, allowed: "finite" });
            }
        }
        if !(max.x > min.x && (max.x - min.x).is_finite()) {
            return Err(CoreError::InvalidParameter {
                field: "rect.max.x",
                value: max.x,
                allowed: "> rect.min.x, with a finite width",
            });
        }
        if !(max.y > min.y && (max.y - min.y).is_finite()) {
            return Err(CoreError::InvalidParameter {
                field: "rect.max.y",
                value: max.y,
                allowed: "> rect.min.y, with a finite height",
            });
        }
        Ok(Rect { min, max })
    }
    /// The rectangle `[0, width] x [0, height]`, validated as [`Rect::try_new`].
    pub fn from_size(width: f64, height: f64) -> Result<Rect> {
        Rect::try_new(DVec2::ZERO, DVec2::new(width, height))
    }
    /// Width (m).
    pub fn width(&self) -> f64 {
        self.max.x - self.min.x
    }
    /// Height (m).
    pub fn height(&self) -> f64 {
        self.max.y - self.min.y
    }
    /// Area (m^2).
    pub fn area(&self) -> f64 {
        self.width() * self.height()
    }
    /// True if `p` lies inside or on the boundary.
    pub fn contains(&self, p: DVec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }
}
