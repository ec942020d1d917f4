//! The calibration search: a bounded Levenberg-Marquardt iteration on the free variables'
//! search coordinates (logarithms of positive parameters), with a Jacobian that starts from
//! the physics of the bonded-particle model ([`prior_jacobian`]) and is refined by Broyden
//! rank-one updates after every evaluation (Broyden 1965) and, when steps stop helping, by
//! finite differences. Residuals are in tolerance units, so "every target met" is
//! `max |r| <= 1` (checked exactly by [`Target::met`]).

use super::params::{FreeVariable, MicroParam};
use super::targets::{MacroProperty, Target};
use crate::error::{LabError, Result};
use dem_core::Material;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A calibration problem.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The starting material; parameters that are not free keep its values.
    pub start: Material,
    /// The free variables.
    pub variables: Vec<FreeVariable>,
    /// The targets.
    pub targets: Vec<Target>,
    /// Most evaluations allowed (the start counts as one).
    pub budget: usize,
}

/// Why an evaluation was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum EvaluationKind {
    /// The starting point.
    Start,
    /// A Levenberg-Marquardt step.
    Step,
    /// A finite-difference probe for the Jacobian.
    Probe,
}

/// One evaluation of the lab tests.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Position in the sequence (0 = start).
    pub index: usize,
    /// Why it was made.
    pub kind: EvaluationKind,
    /// Free-variable values by name (their first parameter's unit).
    pub variables: BTreeMap<String, f64>,
    /// The full material evaluated.
    pub material: Material,
    /// Measured values (SI) by property key; empty if the evaluation failed.
    pub measured: BTreeMap<String, f64>,
    /// Residuals in tolerance units by property key.
    pub residuals: BTreeMap<String, f64>,
    /// Sum of squared residuals (infinite if failed).
    pub cost: f64,
    /// The error, if the lab tests failed for this material.
    pub error: Option<String>,
}

/// How a calibration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum CalibrationStatus {
    /// Every target within tolerance.
    Converged,
    /// The evaluation budget ran out first.
    BudgetExhausted,
    /// No step within the bounds improved the fit any more: the targets are probably not
    /// reachable together with these free variables and bounds.
    Stalled,
}

/// The outcome: every evaluation and the best point found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationReport {
    /// How it ended.
    pub status: CalibrationStatus,
    /// Index of the best evaluation (lowest cost; the converged one if converged).
    pub best: usize,
    /// The best material found.
    pub material: Material,
    /// Targets not met at the best point (keys).
    pub unmet: Vec<String>,
    /// Every evaluation in order.
    pub evaluations: Vec<Evaluation>,
}

/// Measures the macro-properties of a material: returns SI values for (at least) every
/// target's property, or an error message.
pub type Measure<'a> =
    dyn FnMut(&Material) -> std::result::Result<BTreeMap<MacroProperty, f64>, MeasureError> + 'a;

/// Why a measurement failed: any error of the caller's (a lab test, a study's run).
pub type MeasureError = Box<dyn std::error::Error + Send + Sync>;

/// Prior sensitivities `d ln(y) / d ln(x)` (or `d y / d ln(x)` for nu, `d ln y / d phi` for
/// the friction angle) of a macro-property to one micro-parameter, from the scaling of the
/// model: contact and bond forces are linear in the moduli, so at fixed strengths E scales
/// with the moduli (split evenly between contacts and bonds) and strengths do not; failure is
/// a stress criterion and every force law is homogeneous of degree one, so all strengths scale
/// with the bond strengths together (split by failure mode: compression mostly by cohesion,
/// bending and toughness mostly by tensile strength) and E does not; nu of a disk lattice is
/// `(kappa - 1) / (3 kappa + 1)` (plane strain lattice of normal and shear springs), whose
/// slope `4 kappa / (3 kappa + 1)^2` is about 0.2 near kappa = 1.2, split between contacts
/// and bonds; the bond radius multiplier scales bond area (stiffness and strength). The bond
/// gap and the moment factor have no such scaling; their entries were measured at F = 4
/// (seed 1, `docs/calibration.md`): g from 0.2 to 0.6 um raised E by 8 %, the UCS by 40 % and
/// the bending strength by 13 %; beta from 1 to 0.3 raised the UCS by 123 % and the bending
/// strength by 27 %.
pub fn prior_sensitivity(property: MacroProperty, param: MicroParam) -> f64 {
    use MacroProperty as Y;
    use MicroParam as X;
    match (property, param) {
        (Y::YoungsModulus, X::ContactModulus | X::BondModulus) => 0.5,
        (Y::YoungsModulus, X::ContactStiffnessRatio | X::BondStiffnessRatio) => -0.15,
        (Y::YoungsModulus, X::RadiusMultiplier) => 0.5,
        (Y::PoissonRatio, X::ContactStiffnessRatio | X::BondStiffnessRatio) => 0.1,
        (Y::CompressiveStrength, X::Cohesion) => 0.6,
        (Y::CompressiveStrength, X::TensileStrength) => 0.4,
        (Y::BendingStrength | Y::Toughness, X::TensileStrength) => 0.8,
        (Y::BendingStrength | Y::Toughness, X::Cohesion) => 0.2,
        (Y::CompressiveStrength | Y::BendingStrength | Y::Toughness, X::RadiusMultiplier) => 1.0,
        (Y::CompressiveStrength, X::FrictionAngle) => 0.5,
        (Y::BendingStrength | Y::Toughness, X::FrictionAngle) => 0.1,
        // Contact friction resists sliding on closed microcracks: it matters in compression.
        (Y::CompressiveStrength, X::ContactFriction) => 0.3,
        (Y::YoungsModulus, X::BondGap) => 0.07,
        (Y::CompressiveStrength, X::BondGap) => 0.3,
        (Y::BendingStrength | Y::Toughness, X::BondGap) => 0.11,
        (Y::CompressiveStrength, X::MomentFactor) => -1.15,
        (Y::BendingStrength | Y::Toughness, X::MomentFactor) => -0.34,
        _ => 0.0,
    }
}

/// The prior Jacobian `d r_k / d z_v` in tolerance units per search coordinate: the sum of
/// [`prior_sensitivity`] over each variable's parameters, divided by the residual scale.
pub fn prior_jacobian(variables: &[FreeVariable], targets: &[Target]) -> Vec<Vec<f64>> {
    targets
        .iter()
        .map(|t| {
            let scale = if t.property.logarithmic() { (1.0 + t.tolerance).ln() } else { t.tolerance };
            variables
                .iter()
                .map(|v| v.params.iter().map(|&p| prior_sensitivity(t.property, p)).sum::<f64>() / scale)
                .collect()
        })
        .collect()
}

/// Largest step of one search coordinate per iteration: a factor 2 for log coordinates, a
/// quarter of the range for linear ones.
fn trust(v: &FreeVariable) -> f64 {
    if v.params[0].logarithmic() {
        std::f64::consts::LN_2
    } else {
        0.25 * (v.max - v.min)
    }
}

/// Runs the calibration. `measure` is called once per evaluation, in a deterministic
/// sequence (so a cached measure function makes a rerun resume where it stopped);
/// `progress` sees each evaluation as it completes.
pub fn calibrate(
    problem: &Problem,
    measure: &mut Measure<'_>,
    progress: &mut dyn FnMut(&Evaluation),
) -> Result<CalibrationReport> {
    let Problem { start, variables, targets, budget } = problem;
    if variables.is_empty() {
        return Err(LabError::Calibration("no free variables".into()));
    }
    if *budget < 1 {
        return Err(LabError::Calibration(format!("budget = {budget}: allowed >= 1")));
    }
    for v in variables {
        v.validate(start)?;
    }
    let n = variables.len();
    let bounds: Vec<(f64, f64)> = variables.iter().map(|v| v.coordinate_bounds()).collect();
    let clamp =
        |z: &[f64]| -> Vec<f64> { z.iter().zip(&bounds).map(|(&x, &(lo, hi))| x.clamp(lo, hi)).collect() };
    let mut evals: Vec<Evaluation> = Vec::new();
    let mut run = |z: &[f64], kind: EvaluationKind, evals: &mut Vec<Evaluation>| -> Option<Vec<f64>> {
        let mut m = *start;
        for (v, &x) in variables.iter().zip(z) {
            v.apply(&mut m, start, v.from_coordinate(x));
        }
        let names = variables.iter().map(|v| (v.name.clone(), v.value(&m))).collect();
        let outcome =
            m.validate().map_err(|e| e.to_string()).and_then(|_| measure(&m).map_err(|e| e.to_string()));
        let (measured, residuals, cost, error, r) = match outcome {
            Ok(values) => {
                let mut r = Vec::with_capacity(targets.len());
                let mut missing = None;
                for t in targets {
                    match values.get(&t.property) {
                        Some(&y) if y.is_finite() && (!t.property.logarithmic() || y > 0.0) => {
                            r.push(t.residual(y))
                        }
                        _ => missing = Some(t.property.key()),
                    }
                }
                let measured = values.iter().map(|(k, &y)| (k.key().to_string(), y)).collect();
                match missing {
                    Some(key) => {
                        (measured, BTreeMap::new(), f64::INFINITY, Some(format!("no valid {key}")), None)
                    }
                    None => {
                        let res =
                            targets.iter().zip(&r).map(|(t, &x)| (t.property.key().to_string(), x)).collect();
                        let cost = r.iter().map(|x| x * x).sum();
                        (measured, res, cost, None, Some(r))
                    }
                }
            }
            Err(e) => (BTreeMap::new(), BTreeMap::new(), f64::INFINITY, Some(e), None),
        };
        let e = Evaluation {
            index: evals.len(),
            kind,
            variables: names,
            material: m,
            measured,
            residuals,
            cost,
            error,
        };
        progress(&e);
        evals.push(e);
        r
    };
    let met = |e: &Evaluation| {
        e.error.is_none()
            && targets.iter().all(|t| e.measured.get(t.property.key()).is_some_and(|&y| t.met(y)))
    };

    let mut z: Vec<f64> =
        clamp(&variables.iter().map(|v| v.to_coordinate(v.value(start))).collect::<Vec<_>>());
    let mut r = match run(&z, EvaluationKind::Start, &mut evals) {
        Some(r) => r,
        None => {
            return Err(LabError::Calibration(format!(
                "the starting material could not be evaluated: {}",
                evals[0].error.clone().unwrap_or_default()
            )))
        }
    };
    let mut jac = prior_jacobian(variables, targets);
    let mut best = 0;
    let mut mu = 1e-3;
    let mut failures = 0;
    let mut probed_here = false;
    let status = loop {
        if met(&evals[best]) {
            break CalibrationStatus::Converged;
        }
        if evals.len() >= *budget {
            break CalibrationStatus::BudgetExhausted;
        }
        // After two failed steps, rebuild the Jacobian by finite differences (once per point).
        if failures >= 2 && !probed_here && evals.len() + n < *budget {
            probed_here = true;
            for v in 0..n {
                let h = 0.5 * trust(&variables[v]);
                let mut zp = z.clone();
                zp[v] = if z[v] + h <= bounds[v].1 { z[v] + h } else { z[v] - h };
                let dz = zp[v] - z[v];
                if let Some(rp) = run(&zp, EvaluationKind::Probe, &mut evals) {
                    for (row, (a, b)) in jac.iter_mut().zip(rp.iter().zip(&r)) {
                        row[v] = (a - b) / dz;
                    }
                }
            }
            failures = 0;
            mu = 1e-3;
            continue;
        }
        let step = lm_step(&jac, &r, mu, variables, &z);
        let z_new = clamp(&z.iter().zip(&step).map(|(a, b)| a + b).collect::<Vec<_>>());
        let s: Vec<f64> = z_new.iter().zip(&z).map(|(a, b)| a - b).collect();
        let size = s.iter().zip(variables).map(|(x, v)| (x / trust(v)).abs()).fold(0.0, f64::max);
        if size < 1e-3 {
            if probed_here || evals.len() + n >= *budget {
                break CalibrationStatus::Stalled;
            }
            failures = 2;
            continue;
        }
        match run(&z_new, EvaluationKind::Step, &mut evals) {
            Some(r_new) => {
                broyden_update(&mut jac, &s, &r_new, &r);
                let cost_new: f64 = r_new.iter().map(|x| x * x).sum();
                let cost: f64 = r.iter().map(|x| x * x).sum();
                if cost_new < cost {
                    z = z_new;
                    r = r_new;
                    best = evals.len() - 1;
                    mu = (mu / 3.0).max(1e-6);
                    failures = 0;
                    probed_here = false;
                } else {
                    mu *= 4.0;
                    failures += 1;
                }
            }
            None => {
                mu *= 4.0;
                failures += 1;
            }
        }
        if mu > 1e6 {
            break CalibrationStatus::Stalled;
        }
    };
    let b = &evals[best];
    let unmet = targets
        .iter()
        .filter(|t| !b.measured.get(t.property.key()).is_some_and(|&y| t.met(y)))
        .map(|t| t.property.key().to_string())
        .collect();
    Ok(CalibrationReport { status, best, material: b.material, unmet, evaluations: evals })
}

/// The Levenberg-Marquardt step `(J^T J + mu diag(J^T J) + eps I) dz = -J^T r`, each
/// coordinate limited to its trust length (the whole step scaled down together), with the
/// bounds as an active set: a coordinate whose step would cross its bound is moved to the
/// bound and held there, and the step of the others is solved again with that move counted
/// in the residual (so the free variables compensate instead of the clamp spoiling the step).
fn lm_step(jac: &[Vec<f64>], r: &[f64], mu: f64, variables: &[FreeVariable], z: &[f64]) -> Vec<f64> {
    let n = variables.len();
    let bounds: Vec<(f64, f64)> = variables.iter().map(|v| v.coordinate_bounds()).collect();
    let mut held: Vec<Option<f64>> = vec![None; n];
    loop {
        // Residual after the held moves.
        let r_held: Vec<f64> = jac
            .iter()
            .zip(r)
            .map(|(row, &rk)| rk + (0..n).filter_map(|p| held[p].map(|d| row[p] * d)).sum::<f64>())
            .collect();
        let mut a = vec![vec![0.0; n]; n];
        let mut g = vec![0.0; n];
        for (row, &rk) in jac.iter().zip(&r_held) {
            for p in (0..n).filter(|&p| held[p].is_none()) {
                g[p] -= row[p] * rk;
                for q in (0..n).filter(|&q| held[q].is_none()) {
                    a[p][q] += row[p] * row[q];
                }
            }
        }
        let scale = (0..n).map(|p| a[p][p]).fold(0.0, f64::max).max(1e-12);
        for (p, row) in a.iter_mut().enumerate() {
            row[p] += mu * row[p] + 1e-9 * scale;
        }
        let mut dz = solve(a, g);
        let worst = (0..n)
            .filter(|&p| held[p].is_none())
            .map(|p| (dz[p] / trust(&variables[p])).abs())
            .fold(0.0, f64::max);
        if worst > 1.0 {
            dz.iter_mut().for_each(|x| *x /= worst);
        }
        let mut newly_held = false;
        for p in 0..n {
            if held[p].is_none() {
                let (lo, hi) = bounds[p];
                let target = z[p] + dz[p];
                if target < lo || target > hi {
                    held[p] = Some(target.clamp(lo, hi) - z[p]);
                    newly_held = true;
                }
            }
        }
        if !newly_held {
            return (0..n).map(|p| held[p].unwrap_or(dz[p])).collect();
        }
    }
}

/// Broyden's rank-one update `J += (dr - J s) s^T / (s^T s)`.
fn broyden_update(jac: &mut [Vec<f64>], s: &[f64], r_new: &[f64], r_old: &[f64]) {
    let ss: f64 = s.iter().map(|x| x * x).sum();
    if ss == 0.0 {
        return;
    }
    for (row, (a, b)) in jac.iter_mut().zip(r_new.iter().zip(r_old)) {
        let predicted: f64 = row.iter().zip(s).map(|(j, x)| j * x).sum();
        let miss = (a - b) - predicted;
        for (j, x) in row.iter_mut().zip(s) {
            *j += miss * x / ss;
        }
    }
}

/// Solves the small dense system `a x = b` by Gaussian elimination with partial pivoting
/// (`a` symmetric positive definite here, thanks to the damping term).
fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n).max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs())).unwrap_or(c);
        a.swap(c, p);
        b.swap(c, p);
        let d = a[c][c];
        if d == 0.0 {
            continue;
        }
        for r in c + 1..n {
            let f = a[r][c] / d;
            for k in c..n {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for c in (0..n).rev() {
        let s: f64 = (c + 1..n).map(|k| a[c][k] * x[k]).sum();
        x[c] = if a[c][c] == 0.0 { 0.0 } else { (b[c] - s) / a[c][c] };
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::targets::TargetSpec;

    fn var(name: &str, params: Vec<MicroParam>, min: f64, max: f64) -> FreeVariable {
        FreeVariable { name: name.into(), params, min, max }
    }

    /// A smooth stand-in for the lab: power laws with cross-couplings the prior ignores.
    fn model(m: &Material) -> BTreeMap<MacroProperty, f64> {
        let (ec, eb) = (m.contact.emod / 211e9, m.bond.emod / 211e9);
        let k = m.contact.kratio;
        let (s, c) = (m.bond.tensile_strength / 7.8e8, m.bond.cohesion / 5e9);
        BTreeMap::from([
            (MacroProperty::YoungsModulus, 330e9 * ec.powf(0.35) * eb.powf(0.7) * k.powf(-0.2)),
            (MacroProperty::PoissonRatio, 0.02 + 0.2 * (k - 1.0) / (k + 0.5) + 0.01 * ec.ln()),
            (MacroProperty::CompressiveStrength, 1500e6 * s.powf(0.3) * c.powf(0.75)),
            (MacroProperty::BendingStrength, 600e6 * s.powf(0.9) * c.powf(0.05) * ec.powf(0.1)),
        ])
    }

    fn targets(values: &[(MacroProperty, f64)]) -> Vec<Target> {
        values
            .iter()
            .map(|&(p, v)| {
                let spec = if p.logarithmic() {
                    TargetSpec { value: v / p.unit_to_si(), rel_tol: Some(0.05), abs_tol: None }
                } else {
                    TargetSpec { value: v, rel_tol: None, abs_tol: Some(0.02) }
                };
                Target::from_spec(p, &spec).unwrap()
            })
            .collect()
    }

    fn variables() -> Vec<FreeVariable> {
        use MicroParam as X;
        vec![
            var("moduli", vec![X::ContactModulus, X::BondModulus], 5e10, 2e12),
            var("kratio", vec![X::ContactStiffnessRatio, X::BondStiffnessRatio], 1.0, 5.0),
            var("sigma_c", vec![X::TensileStrength], 1e8, 1e10),
            var("c", vec![X::Cohesion], 1e8, 5e10),
        ]
    }

    #[test]
    fn recovers_known_parameters_of_a_smooth_model() {
        let mut truth = Material::table2();
        truth.contact.emod *= 1.4;
        truth.bond.emod *= 1.4;
        truth.contact.kratio = 2.0;
        truth.bond.kratio = 2.0;
        truth.bond.tensile_strength *= 1.3;
        truth.bond.cohesion *= 0.8;
        let y = model(&truth);
        let problem = Problem {
            start: Material::table2(),
            variables: variables(),
            targets: targets(&Vec::from_iter(y)),
            budget: 25,
        };
        let report = calibrate(&problem, &mut |m| Ok(model(m)), &mut |_| {}).unwrap();
        assert_eq!(report.status, CalibrationStatus::Converged, "{:#?}", report.evaluations.last());
        assert!(report.unmet.is_empty());
        assert!(report.evaluations.len() <= 25);
        let best = &report.evaluations[report.best];
        for t in &problem.targets {
            assert!(t.met(best.measured[t.property.key()]));
        }
    }

    #[test]
    fn infeasible_targets_stop_with_the_closest_point() {
        // nu = 0.6 is beyond what kappa <= 5 can give in the model (at most ~0.16).
        let t = targets(&[(MacroProperty::PoissonRatio, 0.6), (MacroProperty::YoungsModulus, 330e9)]);
        let problem = Problem {
            start: Material::table2(),
            variables: variables()[..2].to_vec(),
            targets: t,
            budget: 40,
        };
        let report = calibrate(&problem, &mut |m| Ok(model(m)), &mut |_| {}).unwrap();
        assert_ne!(report.status, CalibrationStatus::Converged);
        assert!(report.unmet.contains(&"nu".to_string()), "{:?}", report.unmet);
        assert_eq!(report.status, CalibrationStatus::Stalled, "{} evaluations", report.evaluations.len());
        let best = &report.evaluations[report.best];
        // The closest point pushes kappa to its upper bound.
        assert!(best.material.contact.kratio > 4.5, "{}", best.material.contact.kratio);
        assert!(report.evaluations.len() <= 40);
    }

    #[test]
    fn failed_evaluations_are_recorded_and_avoided() {
        let y = model(&Material::table2());
        let mut goal = y.clone();
        goal.insert(MacroProperty::CompressiveStrength, y[&MacroProperty::CompressiveStrength] * 1.5);
        let problem = Problem {
            start: Material::table2(),
            variables: variables()[2..].to_vec(),
            targets: targets(&Vec::from_iter(goal.into_iter().filter(|(p, _)| {
                p.test() != super::super::LabTest::Ucs || *p == MacroProperty::CompressiveStrength
            }))),
            budget: 25,
        };
        let mut calls = 0;
        let report = calibrate(
            &problem,
            &mut |m| {
                calls += 1;
                if calls == 2 {
                    Err("simulated engine fault".into())
                } else {
                    Ok(model(m))
                }
            },
            &mut |_| {},
        )
        .unwrap();
        assert_eq!(report.evaluations[1].error.as_deref(), Some("simulated engine fault"));
        assert_eq!(report.status, CalibrationStatus::Converged);
    }

    #[test]
    fn empty_problems_are_refused() {
        let problem = Problem { start: Material::table2(), variables: vec![], targets: vec![], budget: 5 };
        assert!(calibrate(&problem, &mut |m| Ok(model(m)), &mut |_| {}).is_err());
    }

    #[test]
    fn a_variable_held_at_its_bound_leaves_the_others_to_compensate() {
        // r = z0 + z1 - 1 with z0 at its upper bound: the whole step must go to z1.
        use MicroParam as X;
        let vars =
            vec![var("a", vec![X::ContactModulus], 1e10, 1e11), var("b", vec![X::BondModulus], 1e10, 1e12)];
        let z = [1e11f64.ln(), 1e11f64.ln()];
        let step = lm_step(&[vec![1.0, 1.0]], &[-0.6], 1e-6, &vars, &z);
        assert_eq!(step[0], 0.0);
        assert!((step[1] - 0.6).abs() < 1e-3, "{step:?}");
        // Free of its bound, the least-norm split is even.
        let z = [1e10f64.ln() + 1.0, 1e11f64.ln()];
        let step = lm_step(&[vec![1.0, 1.0]], &[-0.6], 1e-6, &vars, &z);
        assert!((step[0] - 0.3).abs() < 1e-3 && (step[1] - 0.3).abs() < 1e-3, "{step:?}");
    }

    #[test]
    fn small_systems_solve() {
        let x = solve(vec![vec![4.0, 1.0], vec![1.0, 3.0]], vec![1.0, 2.0]);
        assert!((4.0 * x[0] + x[1] - 1.0).abs() < 1e-12 && (x[0] + 3.0 * x[1] - 2.0).abs() < 1e-12);
    }
}
