//! Property tests of dem-defects' inputs: pore specs, ellipses and placements built from wild
//! values (NaN, infinities, negatives, extremes, huge counts) either are accepted exactly when
//! in range or refused with an error naming the field, value and allowed range; an accepted
//! placement returns the requested pores obeying its policies; nothing panics. Cases:
//! proptest's default (256, or `PROPTEST_CASES`).

use dem_defects::{place, BoundaryPolicy, DefectError, Ellipse, OverlapPolicy, Placement, PoreSpec, Rect};
use glam::DVec2;
use proptest::prelude::*;

fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-1e-5),
        Just(f64::MAX),
        Just(-f64::MAX),
        Just(f64::MIN_POSITIVE),
        Just(1.0),
        (-7.0..-3.0f64).prop_map(|e| 10f64.powf(e)),
        any::<f64>(),
    ]
}

/// The error text names the field, the value's kind and the allowed range.
fn assert_named(e: &DefectError) {
    let text = e.to_string();
    match e {
        DefectError::InvalidParameter { field, allowed, .. } => {
            assert!(text.contains(field) && text.contains(allowed), "{text}")
        }
        DefectError::Core(dem_core::CoreError::InvalidParameter { field, .. }) => {
            assert!(text.contains(field) && text.contains("allowed"), "{text}")
        }
        DefectError::PlacementFailed { .. } | DefectError::PoreDoesNotFit { .. } => {}
        other => panic!("unexpected error kind {other:?}"),
    }
}

fn ar_ok(ar: f64) -> bool {
    ar.is_finite() && ar > 0.0 && ar <= 1.0
}

proptest! {
    #[test]
    fn pore_specs_accept_exactly_the_documented_ranges(
        count in prop_oneof![0usize..100, Just(usize::MAX)], ar in wild(), b in wild(), p in wild(), area in wild()
    ) {
        let ok = ar_ok(ar) && b.is_finite() && b > 0.0 && (b / ar).is_finite()
            && (std::f64::consts::PI * b * (b / ar)).is_finite();
        match PoreSpec::new(count, ar, b) {
            Ok(s) => {
                prop_assert!(ok);
                prop_assert_eq!((s.count(), s.aspect_ratio(), s.semi_minor()), (count, ar, b));
                if let Ok(c) = s.content(area) {
                    prop_assert!(area > 0.0 && area.is_finite() && c >= 0.0);
                }
            }
            Err(e) => {
                prop_assert!(!ok);
                assert_named(&e);
            }
        }
        match PoreSpec::from_content(count, ar, p, area) {
            Ok(s) => prop_assert!(count >= 1 && ar_ok(ar) && p > 0.0 && p < 1.0 && s.semi_minor() > 0.0),
            Err(e) => assert_named(&e),
        }
    }

    #[test]
    fn ellipses_accept_exactly_finite_ordered_axes(x in wild(), y in wild(), a in wild(), b in wild(), t in wild()) {
        let ok = x.is_finite() && y.is_finite() && t.is_finite() && b.is_finite() && b > 0.0
            && a.is_finite() && a >= b;
        match Ellipse::new(DVec2::new(x, y), a, b, t) {
            // The area may underflow to 0 for subnormal axes, never below.
            Ok(e) => prop_assert!(ok && e.area() >= 0.0),
            Err(e) => {
                prop_assert!(!ok);
                assert_named(&e);
            }
        }
    }

    /// Placement in a region with wild corners, a wild gap, any policy and a small try budget.
    #[test]
    fn placements_are_refused_or_obey_their_policies(
        corners in (wild(), wild(), wild(), wild()),
        gap in prop_oneof![Just(None), wild().prop_map(Some)],
        fully_inside in any::<bool>(),
        tries in 0u32..40,
        count in prop_oneof![0usize..12, Just(usize::MAX)],
        b in (-6.0..-3.0f64).prop_map(|e| 10f64.powf(e)),
        ar in 0.1..=1.0f64,
        seed in any::<u64>(),
    ) {
        let region = Rect::new(DVec2::new(corners.0, corners.1), DVec2::new(corners.2, corners.3));
        let overlap = match gap {
            None => OverlapPolicy::Allow,
            Some(g) => OverlapPolicy::Reject { min_gap: g },
        };
        let boundary = if fully_inside { BoundaryPolicy::FullyInside } else { BoundaryPolicy::CentreInside };
        let placement = Placement::new(region).with_overlap(overlap).with_boundary(boundary).with_max_tries(tries);
        let spec = PoreSpec::new(count, ar, b).unwrap();
        match place(&spec, &placement, seed) {
            Ok(pores) => {
                prop_assert!(Rect::try_new(region.min, region.max).is_ok() && tries >= 1);
                prop_assert_eq!(pores.len(), count);
                for (k, p) in pores.iter().enumerate() {
                    let c = p.centre();
                    prop_assert!(c.x >= region.min.x && c.x <= region.max.x && c.y >= region.min.y && c.y <= region.max.y);
                    prop_assert!(!fully_inside || p.inside_rect(&region));
                    if let Some(g) = gap {
                        prop_assert!(pores[..k].iter().all(|q| !q.overlaps(p, g)));
                    }
                }
            }
            Err(e) => assert_named(&e),
        }
    }
}
