//! Synthetic crack sets and displacement fields with known bands (`docs/modes.md`).

use super::*;
use dem_core::BreakMode;

/// Mean particle radius of the synthetic specimens (m): that of the full-scale runs.
const R: f64 = 11.25e-6;
const D: f64 = 2.0 * R;

fn specimen() -> Rect {
    Rect::from_size(2e-3, 4e-3).unwrap()
}

fn crack(p: DVec2, orientation: f64, step: u64) -> Microcrack {
    Microcrack { midpoint: p, orientation, length: D, mode: BreakMode::Tensile, step }
}

/// Deterministic points spread over the specimen (an additive recurrence, low discrepancy).
fn sprinkle(n: usize, seed: f64) -> Vec<Microcrack> {
    (0..n)
        .map(|k| {
            let t = k as f64 + seed;
            let p = DVec2::new(2e-3 * (t * 0.754_877_666).fract(), 4e-3 * (t * 0.569_840_290).fract());
            crack(p, std::f64::consts::PI * ((t * 0.327).fract() - 0.5) + 1e-6, k as u64)
        })
        .collect()
}

/// Cracks every diameter along the line through `through` at `deg` from +x, inside the specimen.
fn line(through: DVec2, deg: f64) -> Vec<Microcrack> {
    let t = DVec2::new(deg.to_radians().cos(), deg.to_radians().sin());
    let s = specimen();
    (-400..=400)
        .map(|k| through + t * (k as f64 * D))
        .filter(|p| s.contains(*p))
        .map(|p| crack(p, deg.to_radians().rem_euclid(std::f64::consts::PI) - 1e-9, 0))
        .map(|mut c| {
            if c.orientation > std::f64::consts::FRAC_PI_2 {
                c.orientation -= std::f64::consts::PI;
            }
            c
        })
        .collect()
}

/// The displacement grid of particles on a lattice over the specimen, displaced by `u`.
fn field(u: impl Fn(DVec2) -> DVec2) -> DisplacementGrid {
    let reference: Vec<DVec2> = (0..89)
        .flat_map(|i| (0..178).map(move |j| DVec2::new((i as f64 + 0.5) * D, (j as f64 + 0.5) * D)))
        .collect();
    let current: Vec<DVec2> = reference.iter().map(|p| *p + u(*p)).collect();
    DisplacementGrid::from_positions(&specimen(), 6.0 * R, &reference, &current)
}

/// Uniaxial shortening with lateral bulging: the field at the peak.
fn elastic(p: DVec2) -> DVec2 {
    DVec2::new(1.2e-3 * (p.x - 1e-3), -5e-3 * p.y)
}

fn read(cracks: &[Microcrack], motion: Option<&DisplacementGrid>) -> BandReading {
    read_bands(cracks, &specimen(), &[], R, motion, &BandConfig::default()).unwrap()
}

#[test]
fn en_echelon_vertical_segments_stepping_along_65_deg_read_as_one_sliding_shear_band() {
    let centre = DVec2::new(1e-3, 2e-3);
    let t = DVec2::new(65f64.to_radians().cos(), 65f64.to_radians().sin());
    let n = DVec2::new(-t.y, t.x);
    // Vertical segments of six microcracks, one every 4 d along the 65 deg line.
    let mut cracks = Vec::new();
    for k in -22..=22 {
        let c = centre + t * (k as f64 * 4.0 * D);
        for j in -3..3 {
            let p = c + DVec2::new(0.0, (j as f64 + 0.5) * D);
            if specimen().contains(p) {
                cracks.push(crack(p, std::f64::consts::FRAC_PI_2, 0));
            }
        }
    }
    let segments = cracks.len();
    cracks.extend(sprinkle(300, 0.5));
    // The upper-left block slides down the band by 2 um against the lower-right one.
    let slide = |p: DVec2| t * (-1e-6 * (p - centre).dot(n).signum());
    let peak = field(elastic);
    let end = field(|p| elastic(p) * 1.02 + slide(p));
    let motion = failure_increment(&peak, &end).unwrap();
    let r = read(&cracks, Some(&motion));
    assert_eq!(r.bands.len(), 1, "{r:#?}");
    let b = &r.bands[0];
    assert!((b.signed_angle_deg - 65.0).abs() <= 3.0, "{b:?}");
    assert!(b.cracks >= segments * 9 / 10, "{b:?} of {segments}");
    let m = b.motion.expect("the band moves");
    // The uniform-strain fit of the increment takes up part of a jump across the whole
    // specimen (about a fifth here): the rule reads the ratio, not the size.
    assert!(
        m.kind(30.0) == MotionKind::Sliding
            && m.sliding > 1.2e-6
            && m.sliding < 2.2e-6
            && m.opening.abs() < 0.2 * m.sliding,
        "{m:?}"
    );
    assert_eq!((b.kind, r.mode), (BandKind::Shear, FailureMode::BrittleFracture));
    assert!(r.kinematic);
    // Today's macrocrack rule sees the steep segments, not the array.
    let old =
        crate::modes::analyse_microcracks(&cracks, &specimen(), &[], R, &crate::modes::ModeConfig::default())
            .unwrap();
    assert_ne!(old.mode, FailureMode::BrittleFracture);
}

#[test]
fn one_straight_axial_crack_opening_sideways_reads_as_axial_splitting() {
    let mut cracks = line(DVec2::new(0.8e-3, 2e-3), 90.0);
    cracks.extend(sprinkle(300, 0.25));
    let open = |p: DVec2| DVec2::new(0.75e-6 * (p.x - 0.8e-3).signum(), 0.0);
    let motion = failure_increment(&field(elastic), &field(|p| elastic(p) + open(p))).unwrap();
    let r = read(&cracks, Some(&motion));
    assert_eq!(r.bands.len(), 1, "{r:#?}");
    let b = &r.bands[0];
    assert!(b.angle_deg >= 88.0 && (b.centre.x - 0.8e-3).abs() < 2.0 * D, "{b:?}");
    assert!(b.length > 0.9 * 4e-3, "{b:?}");
    let m = b.motion.unwrap();
    assert!(
        m.kind(30.0) == MotionKind::Opening
            && m.opening > 0.9e-6
            && m.opening < 1.6e-6
            && m.sliding < 0.2 * m.opening,
        "{m:?}"
    );
    assert_eq!((b.kind, r.mode), (BandKind::Axial, FailureMode::AxialSplitting));
}

#[test]
fn two_conjugate_bands_in_an_x_read_as_two_bands() {
    let centre = DVec2::new(1e-3, 2e-3);
    let mut cracks = line(centre, 62.0);
    cracks.extend(line(centre, -62.0));
    cracks.extend(sprinkle(200, 0.75));
    let r = read(&cracks, None);
    assert_eq!(r.bands.len(), 2, "{r:#?}");
    let mut angles: Vec<f64> = r.bands.iter().map(|b| b.signed_angle_deg).collect();
    angles.sort_by(f64::total_cmp);
    assert!((angles[0] + 62.0).abs() <= 2.0 && (angles[1] - 62.0).abs() <= 2.0, "{angles:?}");
    // Without a displacement field the kinds come from the directions alone.
    assert!(!r.kinematic && r.bands.iter().all(|b| b.kind == BandKind::Shear && b.motion.is_none()));
    assert_eq!(r.mode, FailureMode::BrittleFracture);
}

#[test]
fn random_sprinkled_damage_reads_as_no_band() {
    for (n, seed) in [(500, 0.1), (3000, 0.2), (8000, 0.3)] {
        let r = read(&sprinkle(n, seed), None);
        assert!(r.bands.is_empty(), "{n} cracks: {r:#?}");
        assert_eq!(r.mode, FailureMode::Undetermined);
    }
    let r = read(&[], None);
    assert!(r.bands.is_empty() && r.in_bands == 0.0);
}

#[test]
fn a_mirror_image_reads_the_same_bands_with_negated_angles() {
    let centre = DVec2::new(1e-3, 2e-3);
    let mut cracks = line(centre, 58.0);
    cracks.extend(line(DVec2::new(0.4e-3, 2e-3), 88.0));
    cracks.extend(sprinkle(300, 0.6));
    let mirrored: Vec<Microcrack> = cracks
        .iter()
        .map(|c| Microcrack {
            midpoint: DVec2::new(2e-3 - c.midpoint.x, c.midpoint.y),
            orientation: if c.orientation == std::f64::consts::FRAC_PI_2 {
                c.orientation
            } else {
                -c.orientation
            },
            ..*c
        })
        .collect();
    let (a, b) = (read(&cracks, None), read(&mirrored, None));
    assert_eq!(a.bands.len(), b.bands.len(), "{a:#?} {b:#?}");
    for (x, y) in a.bands.iter().zip(&b.bands) {
        assert!(
            (x.angle_deg - y.angle_deg).abs() <= 1.0 && (x.length - y.length).abs() <= 8.0 * D,
            "{x:?} {y:?}"
        );
        assert_eq!(x.kind, y.kind);
    }
    assert_eq!(a.mode, b.mode);
}

#[test]
fn a_band_runs_through_the_pores_it_links() {
    // A vertical crack interrupted by three pores 10 d tall: one band through them.
    let pores: Vec<Ellipse> = [1.0e-3, 2.0e-3, 3.0e-3]
        .iter()
        .map(|&y| Ellipse::new(DVec2::new(1e-3, y), 5.0 * D, 2.0 * D, std::f64::consts::FRAC_PI_2).unwrap())
        .collect();
    let cracks: Vec<Microcrack> = line(DVec2::new(1e-3, 2e-3), 90.0)
        .into_iter()
        .filter(|c| !pores.iter().any(|e| e.contains(c.midpoint)))
        .collect();
    let cfg = BandConfig::default();
    let with = read_bands(&cracks, &specimen(), &pores, R, None, &cfg).unwrap();
    assert_eq!(with.bands.len(), 1, "{with:#?}");
    assert!(with.bands[0].length > 0.9 * 4e-3, "{with:#?}");
    let without = read_bands(&cracks, &specimen(), &[], R, None, &cfg).unwrap();
    assert!(without.bands.iter().all(|b| b.length < 0.5 * 4e-3), "{without:#?}");
}

#[test]
fn the_motion_decides_a_clear_case_and_the_direction_a_mixed_one() {
    let c = BandConfig::default();
    let m = |opening: f64, sliding: f64| BandMotion { opening, sliding, samples: 10 };
    // A 65 deg band: shear when it slides or moves mixed, other when it only opens.
    assert_eq!(kind_of(65.0, Some(&m(0.1, 1.0)), &c), BandKind::Shear);
    assert_eq!(kind_of(65.0, Some(&m(1.0, 1.0)), &c), BandKind::Shear);
    assert_eq!(kind_of(65.0, Some(&m(1.0, 0.1)), &c), BandKind::Other);
    // A 75 deg band: shear if it slides (inside the sliding window), axial if it opens or
    // moves mixed (the geometric windows call it axial).
    assert_eq!(kind_of(75.0, Some(&m(0.1, 1.0)), &c), BandKind::Shear);
    assert_eq!(kind_of(75.0, Some(&m(1.0, 0.1)), &c), BandKind::Axial);
    assert_eq!(kind_of(75.0, Some(&m(1.0, 1.0)), &c), BandKind::Axial);
    // A vertical band that slides is neither; a closing band slides.
    assert_eq!(kind_of(88.0, Some(&m(0.1, 1.0)), &c), BandKind::Other);
    assert_eq!(m(-1.0, 0.2).kind(30.0), MotionKind::Sliding);
    // No motion: the geometric windows.
    assert_eq!(kind_of(55.0, None, &c), BandKind::Shear);
    assert_eq!(kind_of(40.0, None, &c), BandKind::Other);
}

#[test]
fn bad_settings_name_the_field() {
    let bad = BandConfig { width_diameters: 0.0, ..BandConfig::default() };
    let e = read_bands(&[], &specimen(), &[], R, None, &bad).unwrap_err().to_string();
    assert!(e.contains("width_diameters"), "{e}");
    let bad = BandConfig { sliding_window_deg: (80.0, 45.0), ..BandConfig::default() };
    let e = read_bands(&[], &specimen(), &[], R, None, &bad).unwrap_err().to_string();
    assert!(e.contains("sliding_window_deg"), "{e}");
    let e = read_bands(&[], &specimen(), &[], -1.0, None, &BandConfig::default()).unwrap_err().to_string();
    assert!(e.contains("mean_radius"), "{e}");
}
