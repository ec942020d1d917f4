//! Random pore placement (paper section 3.2): centres uniform in a rectangle, inclination
//! `theta = 180 deg x U[-1, 1]`, seeded `Pcg64`, with explicit overlap and boundary policies
//! (the paper states neither) and a bounded number of tries per pore.

use crate::ellipse::Ellipse;
use crate::error::{non_negative, DefectError, Result};
use crate::poreset::PoreSpec;
use dem_core::Rect;
use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Whether pores may overlap each other.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum OverlapPolicy {
    /// Pores are placed independently and may overlap (then eq 9 over-counts the pore area).
    Allow,
    /// A candidate closer than `min_gap` (m, `>= 0`) to an already placed pore is rejected,
    /// by the conservative [`Ellipse::overlaps`] test: accepted pores are certainly at least
    /// `min_gap` apart. A gap of about one particle diameter keeps a solid ligament between
    /// neighbouring pores.
    Reject {
        /// Smallest allowed boundary-to-boundary distance between two pores (m).
        min_gap: f64,
    },
}

/// Where pores may lie relative to the placement region.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BoundaryPolicy {
    /// Only the centre must lie in the region: pores may cut the specimen edge (the literal
    /// reading of the paper, "centre coordinates randomly generated in the model").
    CentreInside,
    /// The whole ellipse must lie inside the region (centres are drawn in the region and
    /// rejected until the pore fits), so that every pore removes its full area.
    FullyInside,
}

/// How to place pores: region, policies and the try budget.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Placement {
    /// Rectangle in which centres are drawn (usually the specimen), SI metres.
    pub region: Rect,
    /// Overlap policy.
    pub overlap: OverlapPolicy,
    /// Boundary policy.
    pub boundary: BoundaryPolicy,
    /// Candidates drawn per pore before giving up, `>= 1`.
    pub max_tries_per_pore: u32,
}

impl Placement {
    /// Default try budget per pore.
    pub const DEFAULT_MAX_TRIES: u32 = 10_000;

    /// Placement in `region` with overlaps allowed, centres inside, and
    /// [`Placement::DEFAULT_MAX_TRIES`].
    pub fn new(region: Rect) -> Placement {
        Placement {
            region,
            overlap: OverlapPolicy::Allow,
            boundary: BoundaryPolicy::CentreInside,
            max_tries_per_pore: Placement::DEFAULT_MAX_TRIES,
        }
    }

    /// The same placement with another overlap policy.
    pub fn with_overlap(self, overlap: OverlapPolicy) -> Placement {
        Placement { overlap, ..self }
    }

    /// The same placement with another boundary policy.
    pub fn with_boundary(self, boundary: BoundaryPolicy) -> Placement {
        Placement { boundary, ..self }
    }

    /// The same placement with another try budget per pore.
    pub fn with_max_tries(self, max_tries_per_pore: u32) -> Placement {
        Placement { max_tries_per_pore, ..self }
    }

    /// Checks the policies and the try budget (the region is valid by construction).
    pub fn validate(&self) -> Result<()> {
        Rect::try_new(self.region.min, self.region.max)?;
        if let OverlapPolicy::Reject { min_gap } = self.overlap {
            non_negative("placement.overlap.min_gap", min_gap)?;
        }
        if self.max_tries_per_pore == 0 {
            return Err(DefectError::InvalidParameter {
                field: "placement.max_tries_per_pore",
                value: 0.0,
                allowed: ">= 1",
            });
        }
        Ok(())
    }
}

/// Largest number of pores [`place`] accepts (its cost grows as the square of the count).
pub const MAX_PORES: usize = 1_000_000;

/// Places the `spec.count()` pores of `spec` at random, reproducibly from `seed`.
///
/// Each try draws, from a `Pcg64` seeded with `seed`, the centre `x` then `y` uniformly in
/// `placement.region` and then `theta = pi U[-1, 1]` (paper: 180 deg times a random number in
/// `[-1, 1]`); the candidate is kept if it satisfies the boundary policy and then the overlap
/// policy against the pores placed so far (pores are placed one after the other, never
/// moved). `count = 0` returns no pores. Costs `O(N^2)` overlap tests.
///
/// Errors: an invalid placement; more than [`MAX_PORES`] pores; [`DefectError::PoreDoesNotFit`] when `FullyInside` is
/// impossible (`2b > min(width, height)`); [`DefectError::PlacementFailed`] when a pore finds
/// no admissible candidate within `max_tries_per_pore`, saying how many pores were placed and
/// how many candidates each policy rejected.
pub fn place(spec: &PoreSpec, placement: &Placement, seed: u64) -> Result<Vec<Ellipse>> {
    placement.validate()?;
    let region = placement.region;
    let n = spec.count();
    if n > MAX_PORES {
        return Err(DefectError::InvalidParameter {
            field: "spec.count",
            value: n as f64,
            allowed: "<= 1e6 pores per placement",
        });
    }
    if n > 0
        && placement.boundary == BoundaryPolicy::FullyInside
        && 2.0 * spec.semi_minor() > region.width().min(region.height())
    {
        return Err(DefectError::PoreDoesNotFit {
            semi_minor: spec.semi_minor(),
            width: region.width(),
            height: region.height(),
        });
    }
    let min_gap = match placement.overlap {
        OverlapPolicy::Allow => None,
        OverlapPolicy::Reject { min_gap } => Some(min_gap),
    };
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut pores: Vec<Ellipse> = Vec::with_capacity(n);
    while pores.len() < n {
        let (mut boundary_rejections, mut overlap_rejections) = (0u64, 0u64);
        let mut accepted = None;
        for _ in 0..placement.max_tries_per_pore {
            let x = region.min.x + region.width() * rng.random::<f64>();
            let y = region.min.y + region.height() * rng.random::<f64>();
            let theta = PI * rng.random_range(-1.0..=1.0);
            // The centre is in the region up to rounding of the last ulp; clamp to be exact.
            let centre = DVec2::new(x.min(region.max.x), y.min(region.max.y));
            let pore = spec.pore(centre, theta)?;
            if placement.boundary == BoundaryPolicy::FullyInside && !pore.inside_rect(&region) {
                boundary_rejections += 1;
                continue;
            }
            if let Some(g) = min_gap {
                if pores.iter().any(|q| q.overlaps(&pore, g)) {
                    overlap_rejections += 1;
                    continue;
                }
            }
            accepted = Some(pore);
            break;
        }
        match accepted {
            Some(p) => pores.push(p),
            None => {
                return Err(DefectError::PlacementFailed {
                    placed: pores.len(),
                    requested: n,
                    tries: placement.max_tries_per_pore,
                    boundary_rejections,
                    overlap_rejections,
                    min_gap: min_gap.unwrap_or(0.0),
                })
            }
        }
    }
    Ok(pores)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn region() -> Rect {
        Rect::try_new(DVec2::new(-1e-3, -2e-3), DVec2::new(1e-3, 2e-3)).unwrap()
    }

    fn policy() -> impl Strategy<Value = (OverlapPolicy, BoundaryPolicy)> {
        (
            prop_oneof![
                Just(OverlapPolicy::Allow),
                (0.0..2e-5f64).prop_map(|g| OverlapPolicy::Reject { min_gap: g })
            ],
            prop_oneof![Just(BoundaryPolicy::CentreInside), Just(BoundaryPolicy::FullyInside)],
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Exactly N pores of the spec's size, each obeying both policies.
        #[test]
        fn pores_obey_the_policies(
            n in 0usize..40, ar in 0.2..=1.0f64, b in 10e-6..50e-6f64, seed in any::<u64>(),
            (overlap, boundary) in policy(),
        ) {
            let spec = PoreSpec::new(n, ar, b).unwrap();
            let placement = Placement::new(region()).with_overlap(overlap).with_boundary(boundary);
            let pores = place(&spec, &placement, seed).unwrap();
            prop_assert_eq!(pores.len(), n);
            for (k, e) in pores.iter().enumerate() {
                prop_assert_eq!((e.a(), e.b()), (spec.semi_major(), spec.semi_minor()));
                prop_assert!(region().contains(e.centre()));
                prop_assert!(e.theta().abs() <= PI);
                if boundary == BoundaryPolicy::FullyInside {
                    prop_assert!(e.inside_rect(&region()));
                }
                if let OverlapPolicy::Reject { min_gap } = overlap {
                    for f in &pores[..k] {
                        // Certified: the separating-axis bound is at least the gap.
                        prop_assert!(e.separation(f) >= min_gap - 1e-15, "pores {} too close", k);
                    }
                }
            }
        }

        /// Same seed, same pores; another seed, other pores.
        #[test]
        fn seeded_reproducibility(seed in any::<u64>(), (overlap, boundary) in policy()) {
            let spec = PoreSpec::new(20, 0.5, 30e-6).unwrap();
            let placement = Placement::new(region()).with_overlap(overlap).with_boundary(boundary);
            let first = place(&spec, &placement, seed).unwrap();
            prop_assert_eq!(&first, &place(&spec, &placement, seed).unwrap());
            let other = place(&spec, &placement, seed.wrapping_add(1)).unwrap();
            prop_assert_ne!(&first, &other);
        }
    }

    #[test]
    fn angles_cover_the_full_half_turn_range() {
        let spec = PoreSpec::new(200, 0.5, 5e-6).unwrap();
        let pores = place(&spec, &Placement::new(region()), 7).unwrap();
        let deg: Vec<f64> = pores.iter().map(|e| e.theta().to_degrees()).collect();
        let min = deg.iter().copied().fold(f64::INFINITY, f64::min);
        let max = deg.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!(min < -150.0 && max > 150.0, "theta range [{min}, {max}] deg");
        assert!(deg.iter().all(|d| d.abs() <= 180.0));
        // Roughly uniform: each quarter of [-180, 180] holds 50 +- 20 of the 200 angles.
        for q in 0..4 {
            let lo = -180.0 + 90.0 * q as f64;
            let k = deg.iter().filter(|&&d| d >= lo && d < lo + 90.0).count();
            assert!((30..=70).contains(&k), "quarter {q}: {k}");
        }
        // Centres fill the region: mean near its centre.
        let mean = pores.iter().map(|e| e.centre()).sum::<DVec2>() / 200.0;
        assert!(mean.x.abs() < 2e-4 && mean.y.abs() < 4e-4, "{mean}");
    }

    #[test]
    fn no_pores_for_n_zero() {
        let spec = PoreSpec::new(0, 0.5, 1.0).unwrap();
        let p = Placement::new(region()).with_boundary(BoundaryPolicy::FullyInside);
        assert!(place(&spec, &p, 1).unwrap().is_empty());
    }

    #[test]
    fn failures_say_how_far_placement_got() {
        // 100 pores of 0.25 mm^2 cannot fit disjoint into 8 mm^2.
        let spec = PoreSpec::new(100, 1.0, 2.8e-4).unwrap();
        let p = Placement::new(region())
            .with_overlap(OverlapPolicy::Reject { min_gap: 1e-5 })
            .with_boundary(BoundaryPolicy::FullyInside)
            .with_max_tries(500);
        match place(&spec, &p, 3) {
            Err(DefectError::PlacementFailed {
                placed,
                requested,
                tries,
                boundary_rejections,
                overlap_rejections,
                ..
            }) => {
                assert!(placed > 0 && placed < 100);
                assert_eq!((requested, tries), (100, 500));
                assert_eq!(boundary_rejections + overlap_rejections, 500);
            }
            other => panic!("{other:?}"),
        }
        let text = place(&spec, &p, 3).unwrap_err().to_string();
        assert!(text.contains("of 100 pores") && text.contains("500 tries"), "{text}");

        let big = PoreSpec::new(1, 1.0, 1.5e-3).unwrap();
        assert!(matches!(
            place(&big, &Placement::new(region()).with_boundary(BoundaryPolicy::FullyInside), 0),
            Err(DefectError::PoreDoesNotFit { .. })
        ));
        // Allowed when only the centre must be inside.
        assert_eq!(place(&big, &Placement::new(region()), 0).unwrap().len(), 1);
    }

    #[test]
    fn bad_placements_name_the_field() {
        let spec = PoreSpec::new(1, 1.0, 1e-5).unwrap();
        let field = |p: Placement| match place(&spec, &p, 0) {
            Err(DefectError::InvalidParameter { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        let base = Placement::new(region());
        assert_eq!(field(base.with_max_tries(0)), "placement.max_tries_per_pore");
        assert_eq!(
            field(base.with_overlap(OverlapPolicy::Reject { min_gap: -1.0 })),
            "placement.overlap.min_gap"
        );
        assert_eq!(
            field(base.with_overlap(OverlapPolicy::Reject { min_gap: f64::NAN })),
            "placement.overlap.min_gap"
        );
    }

    #[test]
    fn serde_round_trip() {
        let p = Placement::new(region())
            .with_overlap(OverlapPolicy::Reject { min_gap: 1e-5 })
            .with_boundary(BoundaryPolicy::FullyInside);
        let json = serde_json::to_string(&p).unwrap();
        assert_eq!(serde_json::from_str::<Placement>(&json).unwrap(), p);
    }
}
