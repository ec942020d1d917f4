//! Property tests of the homogenisation formulas over wild inputs (NaN, infinities,
//! negatives, extremes): every scheme accepts exactly `p` in `[0, 1)` and `q >= 0` (the
//! self-consistent one also needs `3p + q < 1`), returns a finite ratio in `(0, 1]` (0 only by underflow), and
//! otherwise names the input, its value and the allowed range. Cases: proptest's default
//! (256, or `PROPTEST_CASES`).

use homog::{pore_measures, HomogError, Scheme};
use proptest::prelude::*;

fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(1.0),
        Just(-1e-300),
        Just(f64::MAX),
        0.0..1.0f64,
        0.0..3.0f64,
        any::<f64>(),
    ]
}

proptest! {
    #[test]
    fn schemes_accept_exactly_their_domain(p in wild(), q in wild()) {
        let in_domain = p.is_finite() && (0.0..1.0).contains(&p) && q.is_finite() && q >= 0.0;
        for scheme in Scheme::ALL {
            match scheme.evaluate(p, q) {
                Ok(e) => {
                    prop_assert!(in_domain, "{} accepted p = {}, q = {}", scheme, p, q);
                    // 0 only by underflow at huge q (the exact value is below f64::MIN_POSITIVE).
                    prop_assert!(e.is_finite() && (0.0..=1.0).contains(&e), "{} gave {}", scheme, e);
                    prop_assert!(e > 0.0 || q > 700.0, "{} gave 0 at p = {}, q = {}", scheme, p, q);
                }
                Err(err @ HomogError::InvalidParameter { .. }) => {
                    prop_assert!(!in_domain);
                    let HomogError::InvalidParameter { field, allowed, .. } = &err else { unreachable!() };
                    let text = err.to_string();
                    prop_assert!(text.contains(field) && text.contains(allowed), "{}", text);
                }
                Err(err @ HomogError::OutOfDomain { .. }) => {
                    prop_assert!(scheme == Scheme::SelfConsistent && in_domain && 3.0 * p + q >= 1.0, "{}", err);
                    prop_assert!(err.to_string().contains("3p + q < 1"));
                }
                Err(other) => prop_assert!(false, "unexpected {:?}", other),
            }
        }
    }

    #[test]
    fn pore_sets_are_measured_or_refused_naming_the_pore(
        pores in proptest::collection::vec((wild(), wild()), 0..5), area in wild()
    ) {
        match pore_measures(&pores, area) {
            Ok(m) => {
                prop_assert!(area.is_finite() && area > 0.0);
                prop_assert!(pores.iter().all(|&(a, b)| a.is_finite() && a >= 0.0 && b.is_finite() && b >= 0.0));
                prop_assert!(m.p >= 0.0 && m.q >= 0.0 || m.p.is_nan() || m.q.is_nan());
                // Overflowing sums are left to the schemes, which refuse them.
                for scheme in Scheme::ALL {
                    if let Ok(e) = m.modulus_ratio(scheme) {
                        prop_assert!(e.is_finite() && (0.0..=1.0).contains(&e), "{} gave {}", scheme, e);
                    }
                }
            }
            Err(e) => {
                let text = e.to_string();
                prop_assert!(text.contains("allowed"), "{}", text);
                if let HomogError::InvalidPore { index, .. } = e {
                    let at = format!("pores[{index}]");
                    prop_assert!(text.contains(&at), "{}", text);
                }
            }
        }
    }
}
