//! The zero-moment force polytope `F_B = F(𝒰 ∩ ker M)` (1.18–1.20, §2.4, §3.4) for any n, α, β.
//!
//! `𝒰 ∩ ker M` is a slice of the input box `Π_k [0, ū_k]` by the (n − r)-dimensional subspace
//! ker M (r = rk M). Its vertices are enumerated exactly: a vertex has at least n − r coordinates
//! at a bound; for every choice of r free coordinates and every assignment of the others to
//! {0, ū_k}, solve `Aᵀ u = 0` (A: orthonormal basis of Im Mᵀ) for the free ones and keep the
//! solution if it lies in the box. Stopped rotors (ū_k = 0) are fixed at 0.
//!
//! When ker M (restricted to running rotors) is 3-dimensional and F maps it onto ℝ³, F_B has the
//! exact H-representation `{f : 0 ≤ (B H⁻¹ f)_k ≤ ū_k}` (B a kernel basis, H = F B): the
//! *exact route*. Otherwise (n ≥ 7: a projection of a higher-dimensional slice) F_B is the
//! validated hull of the vertex images; a kernel of dimension < 3 gives a flat F_B (volume 0).
//! For β = 0 and n = 6 this is the parallelepiped H[0, ū]³ of (2.4)–(2.7).

use nalgebra::{DMatrix, Matrix3, Vector3};
use tiltlab_model::Platform;

use crate::PolytopeError;
use crate::geometry::{affine_dim, dedupe};
use crate::hull::{HullInfo, hull};
use crate::polytope::{FLAT_RTOL, GEOM_RTOL, Halfspace, Polytope};

/// Largest number of box-slice solves allowed (C(n_active, r) · 2^(n_active − r)).
pub const MAX_SLICE_SOLVES: usize = 5_000_000;

/// How a polytope was built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BuildRoute {
    /// Exact H-representation with enumerated vertices.
    Exact,
    /// Validated hull of enumerated points.
    Hull(HullInfo),
    /// Fewer than 3 dimensions (no volume).
    Flat,
}

/// The zero-moment polytope with how it was built.
#[derive(Debug, Clone, PartialEq)]
pub struct ZeroMomentPolytope {
    /// F_B (N).
    pub polytope: Polytope,
    /// Route used.
    pub route: BuildRoute,
    /// Dimension of ker M restricted to running rotors.
    pub kernel_dim: usize,
    /// Vertices of the input slice 𝒰 ∩ ker M (Hz²), one row per vertex.
    pub input_vertices: Vec<Vec<f64>>,
}

/// Which construction to use for F_B.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Exact H-representation where it exists (n − r = 3), hull otherwise. The default.
    #[default]
    Exact,
    /// Always the validated parry hull of the vertex images.
    Hull,
}

/// Orthonormal bases `(r, A, B)` of the row space Im Mᵀ (m × r) and the kernel ker M
/// (m × (m − r)) of the 3 × m moment matrix M (N·m/Hz², body frame; thesis §1.2.2.3, (1.18))
/// given by its columns, with r = rk M decided exactly as
/// [`tiltlab_model::Platform::moment_rank`] does: the number of singular values of M above
/// [`tiltlab_model::platform::RANK_RTOL`] · σ₁.
///
/// Backward-stable route: the thin SVD `Mᵀ = U Σ Vᵀ` (Golub–Kahan, sorted σ₁ ≥ σ₂ ≥ σ₃) gives
/// A = the first r columns of U; the full Householder QR `A = Q R` (Q m × m orthogonal) gives
/// B = the last m − r columns of Q, an orthonormal complement of A to working precision. Both
/// are exact bases of a matrix within ~ε‖M‖ of M (and, for r < 3, of M with its singular values
/// below the rank tolerance set to 0), so `‖M B‖ ≲ m ε ‖M‖ + σ_{r+1}` and `BᵀB = I`, `AᵀB = 0`
/// to ~m ε. (The eigenvectors of the Gram matrix MᵀM used before were accurate only to
/// ~ε (σ₁/σ₃)², which near a rank drop of M made F_B depend on the rotor order: bug B2.)
///
/// # Errors
/// [`PolytopeError::NonFinite`] for a non-finite entry of M.
#[allow(non_snake_case, clippy::type_complexity)]
fn bases(cols: &[Vector3<f64>]) -> Result<(usize, DMatrix<f64>, DMatrix<f64>), PolytopeError> {
    let m = cols.len();
    if m == 0 {
        return Ok((0, DMatrix::zeros(0, 0), DMatrix::zeros(0, 0)));
    }
    for v in cols.iter().flat_map(|c| c.iter()) {
        crate::error::finite("moment matrix M", *v)?;
    }
    let Mt = DMatrix::from_fn(m, 3, |i, j| cols[i][j]);
    let svd = Mt.svd(true, false);
    let rank = tiltlab_model::platform::numerical_rank(svd.singular_values.as_slice());
    let Some(u) = svd.u.filter(|_| rank > 0) else {
        // M = 0 (or no left factor): the whole input space is the kernel
        return Ok((0, DMatrix::zeros(m, 0), DMatrix::identity(m, m)));
    };
    let A = u.columns(0, rank).into_owned();
    // Q = H₁ ⋯ H_r (Householder reflections of A); Qᵀ = Qᵀ I, so B = (rows r.. of Qᵀ)ᵀ
    let mut Qt = DMatrix::identity(m, m);
    A.clone().qr().q_tr_mul(&mut Qt);
    let B = Qt.rows(rank, m - rank).transpose();
    Ok((rank, A, B))
}

fn n_choose_k(n: usize, k: usize) -> usize {
    if k > n {
        return 0;
    }
    let mut r: usize = 1;
    for i in 0..k {
        r = r.saturating_mul(n - i) / (i + 1);
    }
    r
}

/// Vertices of the box slice `{u ∈ Π[0, ū_k] : M u = 0}` (Hz²), exact enumeration.
///
/// # Errors
/// [`PolytopeError::TooLarge`] when the enumeration would exceed [`MAX_SLICE_SOLVES`].
pub fn box_slice_vertices(platform: &Platform) -> Result<Vec<Vec<f64>>, PolytopeError> {
    let n = platform.n_rotors();
    let umax = platform.u_max();
    let mm = platform.moment_matrix();
    let active: Vec<usize> = (0..n).filter(|&k| umax[k] > 0.0).collect();
    let na = active.len();
    if na == 0 {
        // every rotor stopped: the slice is the single point u = 0
        return Ok(vec![vec![0.0; n]]);
    }
    let cols: Vec<Vector3<f64>> = active.iter().map(|&k| mm.column(k).into_owned()).collect();
    let (r, a, _) = bases(&cols)?;
    let solves = n_choose_k(na, r).saturating_mul(1usize << (na - r).min(60));
    if solves > MAX_SLICE_SOLVES {
        return Err(PolytopeError::TooLarge {
            what: "box-slice vertex enumeration",
            size: solves,
            max: MAX_SLICE_SOLVES,
        });
    }
    let umax_scale = active.iter().map(|&k| umax[k]).fold(0.0, f64::max);
    let tol = 1e-10 * umax_scale.max(f64::MIN_POSITIVE);
    let mut out: Vec<Vec<f64>> = Vec::new();
    // constraint rows: Aᵀ (r × na); for a free set S: Aᵀ_S u_S = −Aᵀ_rest u_rest
    let at = a.transpose();
    let mut free = (0..r).collect::<Vec<usize>>();
    loop {
        let sub = DMatrix::from_fn(r, r, |i, j| at[(i, free[j])]);
        if let Some(lu) = Some(sub.lu()).filter(|lu| lu.is_invertible()) {
            let rest: Vec<usize> = (0..na).filter(|k| !free.contains(k)).collect();
            for mask in 0u64..(1u64 << rest.len()) {
                let mut u = vec![0.0; na];
                for (bit, &k) in rest.iter().enumerate() {
                    if mask & (1 << bit) != 0 {
                        u[k] = umax[active[k]];
                    }
                }
                let rhs = nalgebra::DVector::from_fn(r, |i, _| {
                    -rest.iter().map(|&k| at[(i, k)] * u[k]).sum::<f64>()
                });
                let Some(x) = lu.solve(&rhs) else { continue };
                let mut ok = true;
                for (j, &k) in free.iter().enumerate() {
                    let v = x[j];
                    if !v.is_finite() || v < -tol || v > umax[active[k]] + tol {
                        ok = false;
                        break;
                    }
                    u[k] = v.clamp(0.0, umax[active[k]]);
                }
                if ok {
                    let mut full = vec![0.0; n];
                    for (j, &k) in active.iter().enumerate() {
                        full[k] = u[j];
                    }
                    if !out
                        .iter()
                        .any(|v| v.iter().zip(&full).all(|(p, q)| (p - q).abs() <= tol))
                    {
                        out.push(full);
                    }
                }
            }
        }
        // next combination
        let mut i = r;
        loop {
            if i == 0 {
                return Ok(out);
            }
            i -= 1;
            if free[i] < na - r + i {
                free[i] += 1;
                for j in (i + 1)..r {
                    free[j] = free[j - 1] + 1;
                }
                break;
            }
        }
        if r == 0 {
            return Ok(out);
        }
    }
}

/// Running rotors, an orthonormal basis B of ker M over them, and H = F B — when that kernel is
/// 3-dimensional (shared by the two H-representations below).
#[allow(clippy::type_complexity)]
fn kernel_and_h(platform: &Platform) -> Option<(Vec<usize>, DMatrix<f64>, Matrix3<f64>)> {
    let n = platform.n_rotors();
    let umax = platform.u_max();
    let f = platform.force_matrix();
    let active: Vec<usize> = (0..n).filter(|&k| umax[k] > 0.0).collect();
    if active.is_empty() {
        return None;
    }
    let cols: Vec<Vector3<f64>> = active
        .iter()
        .map(|&k| platform.moment_matrix().column(k).into_owned())
        .collect();
    let (_, _, b) = bases(&cols).ok()?;
    if b.ncols() != 3 {
        return None;
    }
    let h = Matrix3::from_fn(|i, j| {
        active
            .iter()
            .enumerate()
            .map(|(a_idx, &k)| f[(i, k)] * b[(a_idx, j)])
            .sum::<f64>()
    });
    Some((active, b, h))
}

/// The exact H-representation `{f : 0 ≤ (B H⁻¹ f)_k ≤ ū_k}` of F_B (running rotors k), when
/// ker M restricted to the running rotors is 3-dimensional and H = F B is invertible; `None`
/// otherwise (n ≥ 7, a stopped rotor on a hexarotor, α = 0, …).
pub fn zero_moment_hrep(platform: &Platform) -> Option<Vec<Halfspace>> {
    let umax = platform.u_max();
    let (active, b, h) = kernel_and_h(platform)?;
    let hinv = h.try_inverse()?;
    let mut hs = Vec::with_capacity(2 * active.len());
    for (a_idx, &k) in active.iter().enumerate() {
        // row of B H⁻¹
        let row =
            Vector3::from_fn(|j, _| (0..3).map(|l| b[(a_idx, l)] * hinv[(l, j)]).sum::<f64>());
        hs.push(Halfspace::new(row, umax[k]).ok()?);
        hs.push(Halfspace::new(-row, 0.0).ok()?);
    }
    Some(hs)
}

/// The box slice in kernel coordinates, `S = {ũ ∈ ℝ³ : 0 ≤ (B ũ)_k ≤ ū_k}` (B an orthonormal
/// basis of ker M over the running rotors), with `|det H|` (H = F B), so that
/// `V_FB = |det H| · vol(S)`; `None` unless the kernel is 3-dimensional. B's rows are well
/// conditioned even where H is nearly singular, which makes this the H-representation to use
/// for an independent volume (`polytope::hrep_volume`). Also returns a bound on |ũ| (Hz²).
pub fn zero_moment_kernel_hrep(platform: &Platform) -> Option<(Vec<Halfspace>, f64, f64)> {
    let umax = platform.u_max();
    let (active, b, h) = kernel_and_h(platform)?;
    let mut hs = Vec::with_capacity(2 * active.len());
    let mut r2 = 0.0;
    for (a_idx, &k) in active.iter().enumerate() {
        let row = Vector3::new(b[(a_idx, 0)], b[(a_idx, 1)], b[(a_idx, 2)]);
        r2 += umax[k] * umax[k];
        if row.norm() < 1e-12 {
            continue; // (B ũ)_k ≡ 0: the bound holds everywhere
        }
        hs.push(Halfspace::new(row, umax[k]).ok()?);
        hs.push(Halfspace::new(-row, 0.0).ok()?);
    }
    Some((hs, h.determinant().abs(), r2.sqrt()))
}

/// The zero-moment polytope F_B of `platform` by `method`.
///
/// # Errors
/// [`PolytopeError::TooLarge`] for an oversized enumeration, [`PolytopeError::HullFailed`] if
/// the hull route cannot produce a validated hull.
pub fn zero_moment_polytope(
    platform: &Platform,
    method: Method,
) -> Result<ZeroMomentPolytope, PolytopeError> {
    let n = platform.n_rotors();
    let umax = platform.u_max();
    let f = platform.force_matrix();
    let verts = box_slice_vertices(platform)?;
    let points: Vec<Vector3<f64>> = verts
        .iter()
        .map(|u| (0..n).map(|k| f.column(k) * u[k]).sum::<Vector3<f64>>())
        .collect();
    let active: Vec<usize> = (0..n).filter(|&k| umax[k] > 0.0).collect();
    let cols: Vec<Vector3<f64>> = active
        .iter()
        .map(|&k| platform.moment_matrix().column(k).into_owned())
        .collect();
    let (_, _, b) = bases(&cols)?;
    let kernel_dim = b.ncols();
    let scale = points
        .iter()
        .map(|p| p.amax())
        .fold(f64::MIN_POSITIVE, f64::max);
    let tol = GEOM_RTOL * scale;
    let (dim, _) = affine_dim(&dedupe(&points, tol), FLAT_RTOL * scale);
    if dim < 3 {
        return Ok(ZeroMomentPolytope {
            polytope: Polytope::flat(&points, scale),
            route: BuildRoute::Flat,
            kernel_dim,
            input_vertices: verts,
        });
    }
    if method == Method::Exact
        && kernel_dim == 3
        && let Some(hs) = zero_moment_hrep(platform)
        && let Ok(p) = Polytope::from_vertices_and_halfspaces(&points, &hs)
    {
        return Ok(ZeroMomentPolytope {
            polytope: p,
            route: BuildRoute::Exact,
            kernel_dim,
            input_vertices: verts,
        });
    }
    let (p, info) = hull(&points)?;
    Ok(ZeroMomentPolytope {
        polytope: p,
        route: BuildRoute::Hull(info),
        kernel_dim,
        input_vertices: verts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;
    use tiltlab_model::presets;

    #[test]
    fn beta_zero_hexarotor_is_parallelepiped_2_7() {
        for deg in [5.0, 25.0, 42.0, 54.5, 71.3, 85.0] {
            let a = f64::to_radians(deg);
            let p = presets::table_2_1(a).expect("valid");
            let zm = zero_moment_polytope(&p, Method::Exact).expect("ok");
            assert_eq!(zm.route, BuildRoute::Exact);
            assert_eq!(zm.polytope.vertices().len(), 8);
            assert_eq!(zm.polytope.facets().len(), 6);
            let cfu: f64 = 1.5e-3 * 108.0 * 108.0;
            let v27 = 12.0 * 3f64.sqrt() * cfu.powi(3) * a.cos() * a.sin().powi(2);
            assert!((zm.polytope.volume() - v27).abs() < 1e-9 * v27, "{deg}");
        }
    }

    #[test]
    fn exact_and_hull_agree_with_dihedral() {
        for (a, b) in [(0.4, 0.2), (0.9, -0.5), (1.2, 0.8), (2.5, 1.0)] {
            let p = presets::hexarotor_table_2_1_params(a, b).expect("valid");
            let e = zero_moment_polytope(&p, Method::Exact).expect("exact");
            let h = zero_moment_polytope(&p, Method::Hull).expect("hull");
            let (ve, vh) = (e.polytope.volume(), h.polytope.volume());
            assert!(
                (ve - vh).abs() <= 1e-9 * ve.max(1.0),
                "{a} {b}: {ve} vs {vh}"
            );
            // every input vertex has zero moment
            for u in &e.input_vertices {
                let (_, tau) = tiltlab_model::dynamics::control_wrench(&p, u).expect("len");
                assert!(tau.norm() < 1e-9);
            }
        }
    }

    #[test]
    fn stopped_rotor_flattens_hexarotor_zero_moment_polytope() {
        let p = presets::hexarotor_table_2_1_params(0.5, 0.3).expect("valid");
        let failed = p.with_stopped_rotor(2).expect("valid");
        let zm = zero_moment_polytope(&failed, Method::Exact).expect("ok");
        assert_eq!(zm.kernel_dim, 2);
        assert_eq!(zm.polytope.volume(), 0.0);
        for u in &zm.input_vertices {
            assert_eq!(u[2], 0.0);
        }
    }

    /// Regression: with every rotor stopped (ū = 0) the kernel basis came from an SVD of an
    /// empty matrix, which panics in nalgebra.
    #[test]
    fn all_rotors_stopped_is_a_point() {
        let p = tiltlab_model::Platform::builder(6)
            .cant(0.5)
            .arm_length(0.4)
            .c_f(1e-3)
            .c_tau(1e-5)
            .u_max(0.0)
            .mass(1.0)
            .build()
            .expect("valid");
        let zm = zero_moment_polytope(&p, Method::Exact).expect("a value");
        assert_eq!(zm.polytope.dim(), Some(0));
        assert_eq!(zm.polytope.volume(), 0.0);
        let a = crate::analyze(&p, Method::Hull).expect("a value");
        assert_eq!((a.v_f, a.v_fb, a.tilt_best_deg), (0.0, 0.0, None));
    }

    /// The running rotors' moment columns of `p` and the 3 × m matrix M they form.
    fn moment_columns(p: &Platform) -> (Vec<Vector3<f64>>, DMatrix<f64>) {
        let cols: Vec<Vector3<f64>> = (0..p.n_rotors())
            .filter(|&k| p.u_max()[k] > 0.0)
            .map(|k| p.moment_matrix().column(k).into_owned())
            .collect();
        let m = DMatrix::from_fn(3, cols.len(), |i, j| cols[j][i]);
        (cols, m)
    }

    /// Bug B2: near a rank drop of M (σ₃/σ₁ down to 1e-8) the bases are backward stable —
    /// checked against M itself, not against the decomposition: ‖M B‖ ≤ 8 m ε ‖M‖ (rank 3),
    /// BᵀB = I, AᵀA = I and AᵀB = 0 to 8 m ε. The eigenvectors of MᵀM used before gave
    /// ‖M B‖/‖M‖ up to ~1e-9 here (ε (σ₁/σ₃)² · σ₃/σ₁).
    #[test]
    fn bases_are_backward_stable_near_a_rank_drop() {
        // cot α* = c_τ/(c_f ℓ): b = c_f ℓ cos α − c_τ sin α = 0 for one spin convention
        let r = presets::TABLE_2_1_CTAU / (presets::TABLE_2_1_CF * presets::TABLE_2_1_ARM);
        let alpha_star = (1.0 / r).atan();
        let mut seen_rank_3_ill = 0;
        for (da, beta) in [
            (1e-4, 0.0),
            (1e-6, 0.0),
            (-1e-8, 0.0),
            (1e-6, 3e-6),
            (0.0, 0.0),
            (1e-5, 1e-2),
        ] {
            for pa in [alpha_star + da, PI - alpha_star - da] {
                let p = presets::hexarotor_table_2_1_params(pa, beta).expect("valid");
                for n_rotors in [6, 7, 8] {
                    let q = presets::star_table_2_1_params(n_rotors, pa, beta).expect("valid");
                    let plats = if n_rotors == 6 {
                        vec![p.clone(), q]
                    } else {
                        vec![q]
                    };
                    for plat in plats {
                        let (cols, m) = moment_columns(&plat);
                        let nc = cols.len();
                        let (rank, a, b) = bases(&cols).expect("finite");
                        let sv = m.clone().svd(false, false).singular_values;
                        let cond = sv[2] / sv[0];
                        let tol = 8.0 * nc as f64 * f64::EPSILON;
                        assert_eq!(rank, plat.moment_rank(), "{pa} {beta}");
                        assert_eq!((a.shape(), b.shape()), ((nc, rank), (nc, nc - rank)));
                        let eye = |k| DMatrix::<f64>::identity(k, k);
                        let dev = |x: DMatrix<f64>| x.amax();
                        assert!(dev(a.transpose() * &a - eye(rank)) <= tol);
                        assert!(dev(b.transpose() * &b - eye(nc - rank)) <= tol);
                        assert!(dev(a.transpose() * &b) <= tol);
                        let mb = (&m * &b).norm() / m.norm();
                        if rank == 3 {
                            assert!(mb <= tol, "{pa} {beta}: ‖MB‖/‖M‖ = {mb:e}, σ₃/σ₁ {cond:e}");
                            if cond < 1e-4 {
                                seen_rank_3_ill += 1;
                            }
                        } else {
                            // the dropped singular direction is in the kernel by decision
                            assert!(mb <= tol + 2.0 * tiltlab_model::platform::RANK_RTOL);
                        }
                    }
                }
            }
        }
        assert!(
            seen_rank_3_ill >= 10,
            "{seen_rank_3_ill} ill-conditioned rank-3 cases"
        );
    }

    #[test]
    fn octarotor_uses_hull_route() {
        let p = presets::octarotor(0.6, 0.1).expect("valid");
        let zm = zero_moment_polytope(&p, Method::Exact).expect("ok");
        assert_eq!(zm.kernel_dim, 5);
        assert!(matches!(zm.route, BuildRoute::Hull(_)));
        assert!(zm.polytope.volume() > 0.0);
    }
}
