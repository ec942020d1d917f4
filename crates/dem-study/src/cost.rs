//! Expected cost of a run before it is made, for balancing shards: particle count times
//! steps, in relative units. Particles scale as solid area / (F r)^2 and steps as the loaded
//! length over a time step proportional to the radius, so cost ~ area * length / F^3.

/// Smallest particle radius at resolution 1 (m), the length unit of the cost (Table 2).
const R_MIN: f64 = 4.5e-6;

/// Relative cost (particles x steps) of loading `solid_area` (m^2) over `loaded_length` (m)
/// at resolution factor `resolution`. Only ratios between runs mean anything.
pub fn run_cost(solid_area: f64, loaded_length: f64, resolution: f64) -> f64 {
    let r = R_MIN * resolution.max(f64::MIN_POSITIVE);
    let particles = solid_area.max(0.0) / (std::f64::consts::PI * r * r);
    let steps = loaded_length.max(0.0) / r;
    particles * steps
}

/// Area (m^2) of `count` elliptical pores of semi-minor axis `b` and aspect ratio `ar = b/a`.
pub fn pore_area(count: usize, ar: f64, b: f64) -> f64 {
    if ar <= 0.0 {
        return 0.0;
    }
    count as f64 * std::f64::consts::PI * (b / ar) * b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coarser_particles_and_pores_make_cheaper_runs() {
        let fine = run_cost(2e-6, 2e-3, 1.0);
        let coarse = run_cost(2e-6, 2e-3, 2.0);
        assert!((fine / coarse - 8.0).abs() < 1e-9, "cost ~ 1/F^3: {fine} / {coarse}");
        let holed = run_cost(2e-6 - pore_area(10, 0.5, 30e-6), 2e-3, 1.0);
        assert!(holed < fine);
        assert_eq!(pore_area(3, 0.0, 1e-5), 0.0);
        assert_eq!(run_cost(-1.0, 1.0, 1.0), 0.0);
    }
}
