//! Synthetic crack fields with known answers, their mirror images, bad input, and the grid
//! clustering against brute force.

use super::*;
use proptest::prelude::*;
use std::f64::consts::PI;

const R: f64 = 10e-6; // mean particle radius (m)
const W: f64 = 1e-3;
const H: f64 = 2e-3;

/// SplitMix64: a small deterministic generator for the synthetic fields.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn sym(&mut self) -> f64 {
        2.0 * self.next() - 1.0
    }
}

fn crack(p: DVec2, orientation: f64, mode: BreakMode) -> Microcrack {
    Microcrack {
        midpoint: p,
        orientation: signed_deg(orientation).to_radians(),
        length: 2.0 * R,
        mode,
        step: 0,
    }
}

/// Microcracks along the segment `a`-`b`, one per particle diameter, `rows` wide (rows one
/// diameter apart), each jittered by up to 0.2 diameters per axis (neighbours stay within 1.5 d); every third one is a shear crack.
fn segment(a: DVec2, b: DVec2, rows: usize, rng: &mut Rng) -> Vec<Microcrack> {
    let d = 2.0 * R;
    let n = ((b - a).length() / d).round() as usize;
    let t = (b - a).normalize();
    let perp = t.perp();
    let mut out = Vec::new();
    for k in 0..=n {
        for r in 0..rows {
            let off = (r as f64 - (rows as f64 - 1.0) / 2.0) * d;
            let p = a + t * (k as f64 * d) + perp * off + DVec2::new(rng.sym(), rng.sym()) * 0.2 * d;
            let mode = if out.len() % 3 == 2 { BreakMode::Shear } else { BreakMode::Tensile };
            out.push(crack(p, PI * rng.sym(), mode));
        }
    }
    out
}

fn mm(x: f64, y: f64) -> DVec2 {
    DVec2::new(x * 1e-3, y * 1e-3)
}

/// A shear band at 62 deg from horizontal through the centre, three rows wide.
fn band(rng: &mut Rng, x0: f64, x1: f64) -> Vec<Microcrack> {
    let s = 62f64.to_radians().tan();
    segment(mm(x0, 1.0 + (x0 - 0.5) * s), mm(x1, 1.0 + (x1 - 0.5) * s), 3, rng)
}

fn specimen() -> Rect {
    Rect::from_size(W, H).unwrap()
}

fn run(cracks: &[Microcrack], pores: &[Ellipse]) -> FailureAnalysis {
    analyse_microcracks(cracks, &specimen(), pores, R, &ModeConfig::default()).unwrap()
}

fn inclined_band() -> Vec<Microcrack> {
    band(&mut Rng(1), 0.05, 0.95)
}

fn two_splits() -> Vec<Microcrack> {
    let mut rng = Rng(2);
    let mut c = segment(mm(0.3, 0.05), mm(0.3, 1.95), 1, &mut rng);
    c.extend(segment(mm(0.7, 0.05), mm(0.72, 1.95), 1, &mut rng));
    c
}

fn mix() -> Vec<Microcrack> {
    let mut rng = Rng(3);
    let mut c = band(&mut rng, 0.1, 0.9);
    c.extend(segment(mm(0.88, 0.05), mm(0.88, 1.45), 1, &mut rng));
    c
}

fn scatter() -> Vec<Microcrack> {
    let mut rng = Rng(4);
    (0..300)
        .map(|k| {
            let mode = if k % 4 == 0 { BreakMode::Shear } else { BreakMode::Tensile };
            crack(DVec2::new(rng.next() * W, rng.next() * H), PI * rng.sym(), mode)
        })
        .collect()
}

#[test]
fn inclined_band_is_brittle_fracture() {
    let a = run(&inclined_band(), &[]);
    assert_eq!(a.macrocracks.len(), 1, "{:?}", a.features);
    let m = &a.macrocracks[0];
    assert!((m.angle_deg - 62.0).abs() < 2.0, "angle {}", m.angle_deg);
    assert!(m.signed_angle_deg > 0.0, "rises to the right: {}", m.signed_angle_deg);
    let expected = 0.9e-3 / 62f64.to_radians().cos();
    assert!((m.length - expected).abs() < 0.05 * expected, "length {} vs {expected}", m.length);
    assert!(m.spans_lateral && !m.spans_axial);
    assert!((m.tensile_count_share - 2.0 / 3.0).abs() < 0.01, "{}", m.tensile_count_share);
    assert!(m.shear_share > 0.8, "{m:?}");
    assert_eq!(a.features.spanning.len(), 1);
    assert_eq!(a.features.shear_band_share, 1.0);
    assert_eq!(a.mode, FailureMode::BrittleFracture);
    assert_eq!(a.mode.letter(), "A");
}

#[test]
fn two_vertical_splits_are_axial_splitting() {
    let a = run(&two_splits(), &[]);
    assert_eq!(a.macrocracks.len(), 2);
    for m in &a.macrocracks {
        assert!(m.angle_deg > 85.0, "{}", m.angle_deg);
        assert!(m.spans_axial && !m.spans_lateral);
        assert!(m.axial_share > 0.9, "{m:?}");
    }
    assert_eq!(a.features.spanning.len(), 2);
    assert!(a.features.axial_fraction.unwrap() > 0.9);
    assert_eq!(a.mode, FailureMode::AxialSplitting);
}

#[test]
fn band_beside_a_split_is_a_mix() {
    let a = run(&mix(), &[]);
    assert_eq!(a.macrocracks.len(), 2);
    // Longest first: the band (1.7 mm) then the split (1.4 mm).
    assert!((a.macrocracks[0].angle_deg - 62.0).abs() < 2.0);
    assert!(a.macrocracks[1].angle_deg > 85.0);
    let f = a.features.axial_fraction.unwrap();
    assert!((f - 1.4 / (1.4 + 0.8 / 62f64.to_radians().cos())).abs() < 0.05, "axial fraction {f}");
    assert_eq!(a.mode, FailureMode::TensileShearMix);
}

#[test]
fn random_scatter_has_no_macrocrack() {
    let c = scatter();
    let a = run(&c, &[]);
    assert!(a.macrocracks.is_empty(), "{:?}", a.macrocracks.first());
    assert_eq!(a.mode, FailureMode::Undetermined);
    assert_eq!(a.features.microcracks, 300);
    assert!((a.features.tensile_fraction - 0.75).abs() < 1e-12);
    assert_eq!(a.features.rose.counts.iter().sum::<u64>(), 300);
}

#[test]
fn a_pore_bridges_two_cracks() {
    let mut rng = Rng(5);
    let mut c = segment(mm(0.5, 0.05), mm(0.5, 0.9), 1, &mut rng);
    c.extend(segment(mm(0.5, 1.1), mm(0.5, 1.95), 1, &mut rng));
    let pore = Ellipse::circle(mm(0.5, 1.0), 0.08e-3).unwrap();
    let apart = run(&c, &[]);
    assert_eq!(apart.macrocracks.len(), 2);
    assert!(apart.macrocracks.iter().all(|m| !m.spans_axial));
    let joined = run(&c, &[pore]);
    assert_eq!(joined.macrocracks.len(), 1);
    assert!(joined.macrocracks[0].spans_axial);
    assert_eq!(joined.macrocracks[0].pores, vec![0]);
    let off = ModeConfig { bridge_pores: false, ..ModeConfig::default() };
    let a = analyse_microcracks(&c, &specimen(), &[pore], R, &off).unwrap();
    assert_eq!(a.macrocracks.len(), 2);
}

#[test]
fn rose_bins_follow_the_crack_lines() {
    let c: Vec<Microcrack> = [0.0, 5.0, 95.0, -5.0, 90.0]
        .iter()
        .map(|d: &f64| crack(DVec2::ZERO, d.to_radians(), BreakMode::Tensile))
        .collect();
    let rose = Rose::of(&c, 18);
    assert_eq!(rose.counts[0], 2); // 0 and 5 deg
    assert_eq!(rose.counts[9], 2); // 90 and 95 deg
    assert_eq!(rose.counts[17], 1); // -5 deg is the line at 175 deg
}

/// Mirror `x -> W - x` (`lr`) and/or `y -> H - y` (`tb`): both flip a line's sign.
fn mirrored(c: &[Microcrack], lr: bool, tb: bool) -> Vec<Microcrack> {
    c.iter()
        .map(|m| {
            let mut m = *m;
            if lr {
                m.midpoint.x = W - m.midpoint.x;
                m.orientation = -m.orientation;
            }
            if tb {
                m.midpoint.y = H - m.midpoint.y;
                m.orientation = -m.orientation;
            }
            m.orientation = signed_deg(m.orientation).to_radians();
            m
        })
        .collect()
}

/// Angles equal modulo 180 deg.
fn same_line(a: f64, b: f64) -> bool {
    let d = (a - b).rem_euclid(180.0);
    !(1e-6..=180.0 - 1e-6).contains(&d)
}

fn assert_mirror(a: &FailureAnalysis, b: &FailureAnalysis, flips: bool) {
    assert_eq!(a.mode, b.mode);
    assert_eq!(a.macrocracks.len(), b.macrocracks.len());
    for (x, y) in a.macrocracks.iter().zip(&b.macrocracks) {
        assert_eq!(x.count, y.count);
        assert!((x.length - y.length).abs() < 1e-9 * x.length.max(1e-12));
        assert!((x.angle_deg - y.angle_deg).abs() < 1e-6);
        let expect = if flips { -x.signed_angle_deg } else { x.signed_angle_deg };
        assert!(same_line(expect, y.signed_angle_deg), "{} vs {}", x.signed_angle_deg, y.signed_angle_deg);
        assert_eq!((x.spans_lateral, x.spans_axial), (y.spans_lateral, y.spans_axial));
        assert!((x.shear_share - y.shear_share).abs() < 1e-9);
        assert!((x.axial_share - y.axial_share).abs() < 1e-9);
    }
    assert_eq!(a.features.rose.counts.len(), b.features.rose.counts.len());
    // The rose of a mirror image is the histogram reversed: bin k <-> bin n-1-k, except
    // for cracks exactly on a bin edge (none in these fields).
    if flips {
        let n = a.features.rose.counts.len();
        for k in 0..n {
            assert_eq!(a.features.rose.counts[k], b.features.rose.counts[n - 1 - k]);
        }
    }
}

#[test]
fn mirrored_and_rotated_fields_give_mirrored_answers() {
    for field in [inclined_band(), two_splits(), mix(), scatter()] {
        let a = run(&field, &[]);
        assert_mirror(&a, &run(&mirrored(&field, true, false), &[]), true);
        assert_mirror(&a, &run(&mirrored(&field, false, true), &[]), true);
        // Both mirrors: a half turn about the centre.
        assert_mirror(&a, &run(&mirrored(&field, true, true), &[]), false);
    }
    // The mirrored band leans the other way and stays a shear band.
    let m = run(&mirrored(&inclined_band(), true, false), &[]);
    assert!(m.macrocracks[0].signed_angle_deg < -60.0);
    assert_eq!(m.mode, FailureMode::BrittleFracture);
}

#[test]
fn bad_input_names_field_value_and_range() {
    let c = inclined_band();
    let cfg = ModeConfig::default();
    for (r, text) in
        [(0.0, "mean_radius = 0e0"), (-1e-6, "mean_radius = -1e-6"), (f64::NAN, "mean_radius = NaN")]
    {
        let e = analyse_microcracks(&c, &specimen(), &[], r, &cfg).unwrap_err().to_string();
        assert!(e.contains(text) && e.contains("> 0 m"), "{e}");
    }
    let bad = ModeConfig { link_diameters: 0.0, ..cfg };
    let e = analyse_microcracks(&c, &specimen(), &[], R, &bad).unwrap_err().to_string();
    assert!(e.contains("link_diameters") && e.contains("> 0"), "{e}");
    let bad = ModeConfig { shear_window_deg: (70.0, 50.0), ..cfg };
    let e = analyse_microcracks(&c, &specimen(), &[], R, &bad).unwrap_err().to_string();
    assert!(e.contains("shear_window_deg.1"), "{e}");
    let flat = Rect::new(DVec2::ZERO, DVec2::new(W, 0.0));
    let e = analyse_microcracks(&c, &flat, &[], R, &cfg).unwrap_err().to_string();
    assert!(e.contains("specimen.max.y"), "{e}");
    let mut nan = c.clone();
    nan[3].midpoint.x = f64::NAN;
    let e = analyse_microcracks(&nan, &specimen(), &[], R, &cfg).unwrap_err().to_string();
    assert!(e.contains("cracks.midpoint.x") && e.contains("NaN"), "{e}");
    // An empty crack list is valid input with nothing to classify.
    let a = analyse_microcracks(&[], &specimen(), &[], R, &cfg).unwrap();
    assert_eq!(a.mode, FailureMode::Undetermined);
    // The serialised analysis reads back equal.
    let a = run(&c, &[]);
    let back: FailureAnalysis = serde_json::from_str(&serde_json::to_string(&a).unwrap()).unwrap();
    assert_eq!(a, back);
}

/// Brute-force groups by pairwise distance, for comparison with the grid.
fn brute_force(c: &[Microcrack], link: f64) -> Vec<Vec<usize>> {
    let n = c.len();
    let mut label: Vec<usize> = (0..n).collect();
    loop {
        let mut changed = false;
        for i in 0..n {
            for j in 0..n {
                if c[i].midpoint.distance(c[j].midpoint) <= link && label[j] > label[i] {
                    label[j] = label[i];
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let mut groups: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for (i, l) in label.iter().enumerate() {
        groups.entry(*l).or_default().push(i);
    }
    groups.into_values().collect()
}

/// Random fields: a few straight cracks plus scatter.
fn field(seed: u64, lines: usize, scatter: usize) -> Vec<Microcrack> {
    let mut rng = Rng(seed);
    let mut c = Vec::new();
    for _ in 0..lines {
        let a = DVec2::new(rng.next() * W, rng.next() * H);
        let b = a + DVec2::from_angle(PI * rng.next()) * (0.3e-3 + 1.2e-3 * rng.next());
        c.extend(segment(a, b, 1 + (rng.next() * 3.0) as usize, &mut rng));
    }
    for _ in 0..scatter {
        c.push(crack(DVec2::new(rng.next() * W, rng.next() * H), PI * rng.sym(), BreakMode::Tensile));
    }
    c
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn grid_clusters_equal_brute_force(seed in 0u64..1_000_000, lines in 0usize..4, n in 0usize..200) {
        let c = field(seed, lines, n);
        let got = cluster(&c, 3.0 * R, &[]);
        prop_assert_eq!(got.members, brute_force(&c, 3.0 * R));
    }

    #[test]
    fn mirror_images_of_random_fields(seed in 0u64..1_000_000, lines in 1usize..4, n in 0usize..200) {
        let c = field(seed, lines, n);
        let a = run(&c, &[]);
        assert_mirror(&a, &run(&mirrored(&c, true, false), &[]), true);
        assert_mirror(&a, &run(&mirrored(&c, true, true), &[]), false);
    }
}

#[test]
fn conjugate_shear_bands_joined_in_an_x_have_a_vertical_axis() {
    // Known limitation of reading the principal axis (docs/modes.md): an X of two bands at
    // +-62 deg is one cluster whose axis is vertical, so it counts as axial; the local-path
    // diagnostics still see two shear bands.
    let mut c = inclined_band();
    c.extend(mirrored(&inclined_band(), true, false));
    let a = run(&c, &[]);
    assert_eq!(a.macrocracks.len(), 1);
    assert!(a.macrocracks[0].angle_deg > 85.0, "{}", a.macrocracks[0].angle_deg);
    assert_eq!(a.features.axial_share, 1.0);
    assert!(a.features.local_shear_share > 0.7, "{:?}", a.features);
}
