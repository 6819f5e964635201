//! Fig 3.2 and Fig A.1: the unconstrained force volume V_F(α, β) over α ∈ [0, π],
//! β ∈ [−π/2, π/2] has as many peaks as the platform has rotors — six for the hexarotor, eight
//! for the octarotor. V_F is π-periodic in α (z_P(α + π) = −z_P(α)), so the α = 0 and α = π
//! columns are one and the same line of the surface and a peak on it counts once.

use std::f64::consts::PI;

use tiltlab_model::presets;
use tiltlab_polytope::sweep::{Grid, StarVolume, local_maxima, sweep};

fn peaks(n: usize, cells: usize) -> Vec<(f64, f64, f64)> {
    let grid = Grid::from_degrees((0.0, 180.0, cells), (-90.0, 90.0, cells));
    let t = presets::TABLE_2_1_CF * presets::TABLE_2_1_UMAX;
    let star = StarVolume::new(n, t).expect("valid");
    let v = sweep(&grid, |a, b| star.volume(a, b).expect("valid"), None);
    local_maxima(&grid, &v, 2, 0.0, Some(PI))
        .iter()
        .map(|p| (p.alpha.to_degrees(), p.beta.to_degrees(), p.value))
        .collect()
}

#[test]
fn fig_3_2_has_six_peaks() {
    let p = peaks(6, 181);
    assert_eq!(p.len(), 6, "{p:?}");
    // symmetric in β ↔ −β
    for (a, b, _) in &p {
        assert!(
            p.iter()
                .any(|(a2, b2, _)| (a - a2).abs() < 1e-9 && (b + b2).abs() < 1e-9)
        );
    }
}

#[test]
fn fig_a_1_has_eight_peaks() {
    let p = peaks(8, 181);
    assert_eq!(p.len(), 8, "{p:?}");
}

#[test]
fn peak_count_is_stable_under_refinement() {
    assert_eq!(peaks(6, 91).len(), 6);
    assert_eq!(peaks(8, 91).len(), 8);
}
