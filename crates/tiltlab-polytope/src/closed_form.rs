//! Closed forms of thesis Chapter 2 for the α-tilted star hexarotor (β = 0).
//!
//! This module is self-contained (only `std` and the crate's error type, [`PolytopeError`]): it
//! is the analytic yardstick against which the general polytope routes (hull, clipping) are
//! checked, and the source of Table 2.3.
//!
//! # Model
//!
//! The platform is described by [`HexParams`]: thrust coefficient `c_f` \[N/Hz²\], input bound
//! `ū = u_max` \[Hz²\] (inputs `u_i = ω_i² ∈ [0, ū]`), weight `w = m g` \[N\] and cant angle `α`
//! \[rad\], `α ∈ Γ_α = [0, π/2)`. Write `s = sin α`, `c = cos α`, `t = tan α` and
//! `k = c_f ū` \[N\]. With `B_α = [I₃ I₃]ᵀ` the zero-moment control force space is the
//! parallelepiped (2.4)–(2.5)
//!
//! ```text
//! F_B = H_α [0, ū]³,   H_α = c_f [ 0    √3 s  −√3 s ]
//!                                [ 2s   −s    −s    ]
//!                                [ 2c   2c    2c    ]
//! ```
//!
//! whose volume is `V_FB = |det(ū H_α)| = 12√3 k³ c s²` (2.6)–(2.7), see [`v_fb`].
//!
//! # Hover cases (§2.5)
//!
//! On the hover plane `f_z = w` the inputs satisfy `ũ₁ + ũ₂ + ũ₃ = w / (2 c_f c)` (2.9). With the
//! dimensionless *load ratio* `S = w / (2 c_f c ū)` ([`hover_load_ratio`]) the four cases are
//!
//! | case | thesis threshold                              | `S`        | section `conv(F_B^h)`        |
//! |------|-----------------------------------------------|------------|------------------------------|
//! | A    | `ū ≥ w/(2 c_f c)`                             | `[0, 1]`   | equilateral triangle         |
//! | B    | `w/(4 c_f c) ≤ ū < w/(2 c_f c)`               | `(1, 2]`   | hexagon (truncated triangle) |
//! | C    | `w/(6 c_f c) ≤ ū < w/(4 c_f c)`               | `(2, 3]`   | equilateral triangle (inverted) |
//! | D    | `ū < w/(6 c_f c)`                             | `(3, ∞)`   | empty: the STH cannot hover  |
//!
//! As α grows `S` grows, so the cases follow each other A → B → C → D at the angles of
//! [`case_boundaries`]. The vertices are Table 2.2's ([`hover_vertices`]), the area is (2.11)
//! ([`hover_area`]), the radii follow the rules after Table 2.2 ([`hover_radii`]) and the
//! extra-hovering volume is (2.12) ([`v_fbh`], with the pyramid quantities of §2.6 in
//! [`PyramidTerms`]).
//!
//! # Identities verified by the tests
//!
//! * `V_FB = |det(ū H_α)|` with `H_α` rebuilt from the spinning axes (2.1) and `F_α B_α`.
//! * Vertices, area and radii equal those of the section of the parallelepiped with the plane
//!   `f_z = w`, computed independently (edge/plane intersections, convex hull, shoelace, distances
//!   to edges and vertices), to 1e-9 relative, every 0.5° on `[0.5°, 89.5°]` for five platforms.
//! * Because `f_z = 2 c_f c ū (t₁ + t₂ + t₃)` for `ũ = ū t`, `t ∈ [0, 1]³`, the extra-hovering
//!   volume is exactly `V_FB · (1 − F₃(S))` with `F₃` the Irwin–Hall CDF of three uniforms.
//!   Case A is `S ∈ [0, 1]`, case B `S ∈ (1, 2]`, case C `S ∈ (2, 3]` and case D `S > 3` (where
//!   `1 − F₃ = 0`): the thesis's cases are exactly the polynomial pieces of `F₃`. (2.12) also
//!   equals the integral of the section area over `f_z ∈ [w, h_max]` (Simpson, exact for the
//!   piecewise-quadratic area).
//! * The inner and outer radii: docs/decisions.md defines `r_i` as the distance from the origin to the
//!   nearest polygon edge (0 if the origin is outside) and `r_o` as the distance to the farthest
//!   vertex. The thesis's rules give exactly these in cases A–C: the section is invariant under
//!   the dihedral group D₃ acting on the `(f_x, f_y)` plane (permuting `ũ` permutes the columns of
//!   `H_α`), so its centroid is the origin (never outside: the "0 if outside" branch never
//!   applies for β = 0), all vertices of a case are equidistant from it (so any vertex gives
//!   `r_o`, in particular `|P₁|` in case B), and the edges come in at most two orbits: in case B
//!   the edges on `ũ_k = 0` lie at distance `w t / 2 = |f_y,2|` and those on `ũ_k = ū` at
//!   `3 k s − w t / 2 = |f_y,5|`, each with its foot at the edge midpoint. The rules and the
//!   definitions therefore never differ on `Γ_α`; at `α = 0` (and at `S = 3`) the section is the
//!   single point `0` and both give `r_i = r_o = 0`.
//!
//! # Discrepancies with the printed thesis
//!
//! All closed forms (2.7), (2.11), (2.12), Table 2.2's coordinates and the radius rules are
//! correct as printed (verified above). The discrepancies are in presentation and in Table 2.3:
//!
//! 1. **Vertex order in Table 2.2.** The shoelace formula (2.10) needs the vertices in cyclic
//!    order, but the printed order of case B (`P₁ … P₆`) is not a cycle of the hexagon (`P₂`,
//!    `P₃` are not adjacent): in printed order (2.10) gives a self-intersecting polygon whose
//!    "area" is 328.95 N² instead of 1022.29 N² (Table 2.1 platform, `g = 9.81`, `α = 42°`).
//!    The printed triangles (cases A and C) are in clockwise order, which (2.10)'s absolute value
//!    tolerates. [`hover_vertices`] returns counter-clockwise cycles: `[P₁, P₃, P₂]` in cases A and
//!    C and `[P₁, P₅, P₆, P₃, P₄, P₂]` in case B (`Pⱼ` = Table 2.2's j-th row).
//! 2. **Table 2.3, `V_FBh` row.** The printed digits (23450, 20577, 15441, 14802, 7089) are
//!    reproduced with standard gravity `g₀ = 9.80665 m/s²`, not with the `g = 9.81 m/s²` used by
//!    every other row, which gives 23438, 20560, 15423, 14784, 7074 (≈ 0.05–0.2 % lower). This
//!    confirms docs/decisions.md.
//! 3. **Table 2.3, `A_FBh` at 60.5°.** Printed 1222; the closed form gives 1222.504 N² with
//!    `g = 9.81` (rounds to 1223) and 1224.119 N² with `g₀` (1224). No gravity matches; the
//!    cell is off by one in the last digit. The 9.81 value lies only 0.004 N² above the rounding
//!    threshold 1222.5 (α = 60.5° is 0.12° from the B/C boundary, where the area falls by
//!    ≈ 122 N² per degree), so a shift of α by 4e-5° or of `g` by 1e-6 relative explains the
//!    printed digit; we keep the exact value. Every other cell of the V_FB, A_FBh, r_o and r_i rows matches with `g = 9.81`.
//! 4. **ψ and `a` in §2.6.** ψ is introduced as an angle in `[0, 180°]` "between the edge and the
//!    height `h_Δ`"; the edge is a column of `ū H_α` (length `2 c_f ū`, vertical component
//!    `2 c_f c ū`), so ψ = α exactly (docs/decisions.md: `tan ψ = tan α`). The text writes both `ā` and
//!    `a` for the same segment `a = h_Δ tan ψ`, the circumradius of the small pyramid's base.
//! 5. **Notation.** (2.11) writes `mg tα` for `m g tan α`; (2.8) names the hover plane `F_B`
//!    (it is the plane `f_z = m g`), and §2.6 writes `A_{F_B}^h` for `A_{F_B^h}`.
//!
//! # Input domain and robustness
//!
//! [`HexParams::new`] rejects malformed input. The fields are public for struct-literal
//! convenience; the functions assume `new`'s invariants (check a hand-built value with
//! [`HexParams::validate`]). No function panics for any input; for validated input every
//! returned `f64` is finite (except [`hover_load_ratio`], which may be `+∞` when `c_f ū cos α`
//! underflows to 0 — case D), and degenerate inputs give exact zeros rather than NaN (`α = 0`:
//! zero volume, the section is the point `0`).

use std::f64::consts::FRAC_PI_2;

use crate::error::PolytopeError;

/// √3 (`std::f64::consts::SQRT_3` is not stable).
const SQRT_3: f64 = 1.732_050_807_568_877_2;

/// Largest admitted `c_f ū` \[N\]; keeps every N³ quantity (at most ≈ 100 (c_f ū)³) finite.
pub const MAX_THRUST_SCALE: f64 = 1e100;

/// The gravity `g` \[m/s²\] of Table 2.3's `V_FB`, `A_FBh`, `r_o` and `r_i` rows.
pub const THESIS_GRAVITY: f64 = 9.81;

/// Standard gravity `g₀` \[m/s²\]; Table 2.3's printed `V_FBh` row matches it instead of 9.81.
pub const STANDARD_GRAVITY: f64 = 9.806_65;

/// Parameters of an α-tilted star hexarotor (β = 0, six equal rotors), §1.2.2 and (2.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HexParams {
    /// Thrust coefficient `c_f` \[N/Hz²\], `> 0`.
    pub c_f: f64,
    /// Input upper bound `ū` \[Hz²\] (`u_i = ω_i² ∈ [0, ū]`), `> 0`.
    pub u_max: f64,
    /// Weight `w = m g` \[N\], `> 0`.
    pub weight: f64,
    /// Cant angle `α` \[rad\], in `Γ_α = [0, π/2)`.
    pub alpha: f64,
}

impl HexParams {
    /// Validated parameters.
    ///
    /// # Errors
    ///
    /// [`PolytopeError::NonFinite`] if a field is NaN or infinite;
    /// [`PolytopeError::OutOfRange`] if `c_f`, `u_max` or `weight` is not positive, if `alpha`
    /// is outside `[0, π/2)`, or if `c_f · u_max` exceeds [`MAX_THRUST_SCALE`] (so that volumes
    /// in N³ cannot overflow).
    pub fn new(c_f: f64, u_max: f64, weight: f64, alpha: f64) -> Result<Self, PolytopeError> {
        let params = Self {
            c_f,
            u_max,
            weight,
            alpha,
        };
        params.validate()?;
        Ok(params)
    }

    /// Validated parameters from a mass `m` \[kg\] and gravity `g` \[m/s²\] (`weight = m g`).
    ///
    /// # Errors
    ///
    /// As [`HexParams::new`], plus [`PolytopeError::NonFinite`] /
    /// [`PolytopeError::OutOfRange`] for a non-finite or non-positive `mass` or `g`.
    pub fn from_mass(
        c_f: f64,
        u_max: f64,
        mass: f64,
        g: f64,
        alpha: f64,
    ) -> Result<Self, PolytopeError> {
        check_positive("mass", mass)?;
        check_positive("g", g)?;
        Self::new(c_f, u_max, mass * g, alpha)
    }

    /// The case-study platform of Table 2.1 (`m = 3.5 kg`, `c_f = 1.5e−3 N/Hz²`,
    /// `ū = 108² Hz²`) with gravity `g` \[m/s²\] and cant angle `alpha` \[rad\].
    ///
    /// # Errors
    ///
    /// As [`HexParams::from_mass`] (only `g` and `alpha` can be wrong).
    pub fn table_2_1(alpha: f64, g: f64) -> Result<Self, PolytopeError> {
        Self::from_mass(1.5e-3, 108.0 * 108.0, 3.5, g, alpha)
    }

    /// Checks the invariants that [`HexParams::new`] enforces (useful for struct literals).
    ///
    /// # Errors
    ///
    /// As [`HexParams::new`].
    pub fn validate(&self) -> Result<(), PolytopeError> {
        check_positive("c_f", self.c_f)?;
        check_positive("u_max", self.u_max)?;
        check_positive("weight", self.weight)?;
        check_finite("alpha", self.alpha)?;
        if !(0.0..FRAC_PI_2).contains(&self.alpha) {
            return Err(PolytopeError::OutOfRange {
                field: "alpha",
                value: self.alpha,
                expected: "0 ≤ α < π/2 rad (Γ_α)",
            });
        }
        let scale = self.c_f * self.u_max;
        if !scale.is_finite() || scale > MAX_THRUST_SCALE {
            return Err(PolytopeError::OutOfRange {
                field: "c_f * u_max",
                value: scale,
                expected: "c_f·ū ≤ 1e100 N (MAX_THRUST_SCALE)",
            });
        }
        Ok(())
    }

    /// `(sin α, cos α, tan α)`; `cos α > 0` on `Γ_α` (also at the largest `f64` below π/2).
    fn trig(&self) -> (f64, f64, f64) {
        let (s, c) = self.alpha.sin_cos();
        (s, c, s / c)
    }

    /// `k = c_f ū` \[N\]: half the length of a generator of `F_B`.
    fn thrust_scale(&self) -> f64 {
        self.c_f * self.u_max
    }
}

fn check_finite(field: &'static str, value: f64) -> Result<(), PolytopeError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(PolytopeError::NonFinite { field, value })
    }
}

fn check_positive(field: &'static str, value: f64) -> Result<(), PolytopeError> {
    check_finite(field, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(PolytopeError::OutOfRange {
            field,
            value,
            expected: "> 0",
        })
    }
}

/// The gravity-compensation cases of §2.5 (see the module docs' table).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum HoverCase {
    /// `ū ≥ w/(2 c_f c_α)` (`S ≤ 1`): one rotor pair can hover the platform; triangle section.
    A,
    /// `w/(4 c_f c_α) ≤ ū < w/(2 c_f c_α)` (`1 < S ≤ 2`): two pairs are needed; hexagon section.
    B,
    /// `w/(6 c_f c_α) ≤ ū < w/(4 c_f c_α)` (`2 < S ≤ 3`): all rotors are needed; triangle.
    C,
    /// `ū < w/(6 c_f c_α)` (`S > 3`): the platform cannot hover; the section is empty.
    D,
}

impl HoverCase {
    /// Number of vertices of `conv(F_B^h)` in this case (`n_A = n_C = 3`, `n_B = 6`, D: 0).
    pub fn vertex_count(self) -> usize {
        match self {
            Self::A | Self::C => 3,
            Self::B => 6,
            Self::D => 0,
        }
    }
}

/// The load ratio `S = w / (2 c_f c_α ū)` (dimensionless): the input sum per rotor pair needed to
/// hover, `ũ₁ + ũ₂ + ũ₃ = w/(2 c_f c_α)` (2.9), in units of `ū`.
///
/// Case A is `S ∈ [0, 1]`, B `(1, 2]`, C `(2, 3]`, D `S > 3`; the extra-hovering fraction of
/// `F_B` is `1 − F₃(S)` with `F₃` the Irwin–Hall CDF of three uniforms. Never panics; `+∞` when
/// `c_f ū cos α` underflows to 0.
pub fn hover_load_ratio(p: &HexParams) -> f64 {
    let (_, c, _) = p.trig();
    p.weight / (2.0 * p.c_f * c * p.u_max)
}

/// The case of §2.5, by the thesis's thresholds on `ū` (equivalently on [`hover_load_ratio`]).
///
/// The boundary values belong to the earlier case (`ū = w/(2 c_f c_α)` is A). Never panics;
/// parameters that are NaN classify as [`HoverCase::D`].
pub fn hover_case(p: &HexParams) -> HoverCase {
    let (_, c, _) = p.trig();
    // `q = w / (c_f c_α)` [Hz²] is twice the input sum `ũ₁ + ũ₂ + ũ₃` needed to hover (2.9).
    let q = p.weight / (p.c_f * c);
    if p.u_max >= q / 2.0 {
        HoverCase::A
    } else if p.u_max >= q / 4.0 {
        HoverCase::B
    } else if p.u_max >= q / 6.0 {
        HoverCase::C
    } else {
        HoverCase::D
    }
}

/// The cant angles \[rad\] where the case changes A → B, B → C and C → D:
/// `[acos(w/(2 c_f ū)), acos(w/(4 c_f ū)), acos(w/(6 c_f ū))]`, non-decreasing.
///
/// Case A holds for `α ∈ [0, α_AB]`, B for `(α_AB, α_BC]`, C for `(α_BC, α_CD]`, D beyond. When
/// an argument exceeds 1 the boundary is clamped to 0: the preceding case is empty on `Γ_α`
/// (for instance `w > 2 c_f ū` gives `α_AB = 0`, no case A). Arguments are `c_f` \[N/Hz²\],
/// `u_max` \[Hz²\] and `weight` \[N\], expected positive and finite (as [`HexParams::new`]
/// checks); otherwise the result is meaningless (NaN inputs give NaN) but the function does not
/// panic.
pub fn case_boundaries(c_f: f64, u_max: f64, weight: f64) -> [f64; 3] {
    let k = c_f * u_max;
    [2.0, 4.0, 6.0].map(|n| {
        let ratio = weight / (n * k);
        if ratio > 1.0 { 0.0 } else { ratio.acos() }
    })
}

/// The matrix `H_α = F_α B_α` of (2.4) \[N/Hz²\], row-major: `f_c^B = H_α ũ_B`.
pub fn h_matrix(p: &HexParams) -> [[f64; 3]; 3] {
    let (s, c, _) = p.trig();
    let cf = p.c_f;
    [
        [0.0, cf * SQRT_3 * s, -cf * SQRT_3 * s],
        [2.0 * cf * s, -cf * s, -cf * s],
        [2.0 * cf * c, 2.0 * cf * c, 2.0 * cf * c],
    ]
}

/// Zero-moment control force volume (2.7) \[N³\]: `V_FB = 12√3 (c_f ū)³ c_α s_α²`,
/// equal to `|det(ū H_α)|` (2.6).
///
/// Zero at `α = 0` (collinear hexarotor, flat polytope). Never panics.
pub fn v_fb(p: &HexParams) -> f64 {
    let (s, c, _) = p.trig();
    let k = p.thrust_scale();
    12.0 * SQRT_3 * k * k * k * c * s * s
}

/// Vertices `(f_x, f_y)` \[N\] of `conv(F_B^h)`, the section of `F_B` with the hover plane
/// `f_z = w` (Table 2.2), in counter-clockwise order; empty in case D.
///
/// With `P_j` the j-th row of Table 2.2 for the case, the order is `[P₁, P₃, P₂]` in cases A and
/// C and `[P₁, P₅, P₆, P₃, P₄, P₂]` in case B (the printed order is not cyclic in case B; see the
/// module docs). Table 2.2 (`t = tan α`, `k = c_f ū`):
///
/// * A: `P₁ = (√3/2 w t, −w t/2)`, `P₂ = (−√3/2 w t, −w t/2)`, `P₃ = (0, w t)`;
/// * B: `P₁ = (√3 k s, w t − 3 k s)`, `P₂ = (√3 (2 k s − w t/2), −w t/2)`, `P₃ = (−√3 k s, w t −
///   3 k s)`, `P₄ = (−√3 (2 k s − w t/2), −w t/2)`, `P₅ = (√3 (w t/2 − k s), 3 k s − w t/2)`,
///   `P₆ = (−√3 (w t/2 − k s), 3 k s − w t/2)`;
/// * C: `P₁ = (√3 (3 k s − w t/2), 3 k s − w t/2)`, `P₂ = (0, w t − 6 k s)`,
///   `P₃ = (−√3 (3 k s − w t/2), 3 k s − w t/2)`.
///
/// At `α = 0` all vertices are `(0, 0)`. Never panics.
pub fn hover_vertices(p: &HexParams) -> Vec<[f64; 2]> {
    let (s, _, t) = p.trig();
    let k = p.thrust_scale();
    let wt = p.weight * t;
    let half_wt = 0.5 * wt;
    match hover_case(p) {
        HoverCase::A => {
            let p1 = [0.5 * SQRT_3 * wt, -half_wt];
            let p2 = [-0.5 * SQRT_3 * wt, -half_wt];
            let p3 = [0.0, wt];
            vec![p1, p3, p2]
        }
        HoverCase::B => {
            let ks = k * s;
            let p1 = [SQRT_3 * ks, wt - 3.0 * ks];
            let p2 = [SQRT_3 * (2.0 * ks - half_wt), -half_wt];
            let p3 = [-SQRT_3 * ks, wt - 3.0 * ks];
            let p4 = [-SQRT_3 * (2.0 * ks - half_wt), -half_wt];
            let p5 = [SQRT_3 * (half_wt - ks), 3.0 * ks - half_wt];
            let p6 = [-SQRT_3 * (half_wt - ks), 3.0 * ks - half_wt];
            vec![p1, p5, p6, p3, p4, p2]
        }
        HoverCase::C => {
            let r = 3.0 * k * s - half_wt;
            let p1 = [SQRT_3 * r, r];
            let p2 = [0.0, wt - 6.0 * k * s];
            let p3 = [-SQRT_3 * r, r];
            vec![p1, p3, p2]
        }
        HoverCase::D => Vec::new(),
    }
}

/// Shoelace/Gauss area (2.10) \[N²\] of a polygon given by its vertices in cyclic order (either
/// orientation): `½ |Σ_j (x_j y_{j+1} − x_{j+1} y_j)|`. Zero for fewer than three vertices.
pub fn shoelace_area(vertices: &[[f64; 2]]) -> f64 {
    let n = vertices.len();
    if n < 3 {
        return 0.0;
    }
    let twice: f64 = (0..n)
        .map(|j| {
            let [x0, y0] = vertices[j];
            let [x1, y1] = vertices[(j + 1) % n];
            x0 * y1 - x1 * y0
        })
        .sum();
    0.5 * twice.abs()
}

/// Area `A_FBh` of `conv(F_B^h)` (2.11) \[N²\]:
///
/// * A: `(3√3/4) (w t_α)²`;
/// * B: `(3√3/4) (w t_α)² − 9√3 (w t_α/2 − c_f ū s_α)²`;
/// * C: `3√3 (3 c_f ū s_α − w t_α/2)²`;
/// * D: `0` (empty section).
///
/// Equals [`shoelace_area`] of [`hover_vertices`]. Zero at `α = 0`. Never panics.
pub fn hover_area(p: &HexParams) -> f64 {
    let (s, _, t) = p.trig();
    let ks = p.thrust_scale() * s;
    let wt = p.weight * t;
    match hover_case(p) {
        HoverCase::A => 0.75 * SQRT_3 * wt * wt,
        HoverCase::B => {
            let cut = 0.5 * wt - ks;
            0.75 * SQRT_3 * wt * wt - 9.0 * SQRT_3 * cut * cut
        }
        HoverCase::C => {
            let r = 3.0 * ks - 0.5 * wt;
            3.0 * SQRT_3 * r * r
        }
        HoverCase::D => 0.0,
    }
}

/// Inner and outer radii `(r_i, r_o)` \[N\] of `conv(F_B^h)` (rules after Table 2.2), `None` in
/// case D (empty section):
///
/// * A: `r_i = |f_y,1| = w t/2`, `r_o = |f_y,3| = w t`;
/// * B: `r_i = min{|f_y,2|, |f_y,5|} = min{w t/2, 3 k s − w t/2}`, `r_o = |(f_x,1, f_y,1)|`;
/// * C: `r_i = |f_y,1| = 3 k s − w t/2`, `r_o = |f_y,2| = 6 k s − w t`.
///
/// These coincide with the definitions of docs/decisions.md ("Hover-plane section and its radii") (nearest edge, farthest vertex, both circles
/// centred at the origin) on all of `Γ_α`; see the module docs. `Some((0, 0))` at `α = 0`.
/// Never panics.
pub fn hover_radii(p: &HexParams) -> Option<(f64, f64)> {
    let (s, _, t) = p.trig();
    let ks = p.thrust_scale() * s;
    let wt = p.weight * t;
    let half_wt = 0.5 * wt;
    match hover_case(p) {
        HoverCase::A => Some((half_wt.abs(), wt.abs())),
        HoverCase::B => {
            let r_i = half_wt.abs().min((3.0 * ks - half_wt).abs());
            let r_o = (SQRT_3 * ks).hypot(wt - 3.0 * ks);
            Some((r_i, r_o))
        }
        HoverCase::C => Some(((3.0 * ks - half_wt).abs(), (wt - 6.0 * ks).abs())),
        HoverCase::D => None,
    }
}

/// The pyramid quantities of §2.6 (Figure 2.7) used by (2.12).
///
/// `P̄` is the large pyramid with apex at the top vertex `ū H_α 1₃` of `F_B` (height `h_max`)
/// and base on the hover plane; `P̲` is one of the three small pyramids removed from it in case
/// B: a translate of `P̄`'s apex cone with apex at a vertex of `F_B` at height `4 c_f c_α ū`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PyramidTerms {
    /// `h_max = (e₃ᵀ F_α)(ū 1₆) = 6 c_f c_α ū` \[N\]: the largest vertical force.
    pub h_max: f64,
    /// `h_+ = h_max − w` \[N\]: height of `P̄` (negative in case D).
    pub h_plus: f64,
    /// `h_Δ = h_+ − 2 c_α c_f ū` \[N\]: height of `P̲` (≤ 0 in cases C and D, where no small
    /// pyramid is cut; > 2 c_α c_f ū in case A, where the three would overlap and (2.12) uses
    /// another form).
    pub h_delta: f64,
    /// `ψ` \[rad\]: angle between a generator edge of `F_B` and `e₃`; `tan ψ = tan α`, so `ψ = α`.
    pub psi: f64,
    /// `a = max(h_Δ, 0) tan ψ` \[N\]: circumradius of `P̲`'s base (clamped at 0 when `h_Δ ≤ 0`).
    pub a: f64,
    /// `ℓ_Δ = 2 sin 60° a = √3 a` \[N\]: side of `P̲`'s equilateral base.
    pub l_delta: f64,
    /// `A_Δ = (√3/4) ℓ_Δ²` \[N²\]: area of `P̲`'s base.
    pub area_delta: f64,
    /// `V_Δ = ⅓ A_Δ max(h_Δ, 0)` \[N³\]: volume of `P̲`.
    pub v_delta: f64,
}

/// The §2.6 quantities for `p` (valid in every case; see the field docs). Never panics.
pub fn pyramid_terms(p: &HexParams) -> PyramidTerms {
    let (_, c, t) = p.trig();
    let k = p.thrust_scale();
    let h_max = 6.0 * k * c;
    let h_plus = h_max - p.weight;
    let h_delta = h_plus - 2.0 * c * k;
    let h_cut = h_delta.max(0.0);
    let a = h_cut * t;
    let l_delta = 2.0 * (0.5 * SQRT_3) * a;
    let area_delta = 0.25 * SQRT_3 * l_delta * l_delta;
    let v_delta = area_delta * h_cut / 3.0;
    PyramidTerms {
        h_max,
        h_plus,
        h_delta,
        psi: p.alpha,
        a,
        l_delta,
        area_delta,
        v_delta,
    }
}

/// Extra-hovering control force volume (2.12) \[N³\], the volume of `{f ∈ F_B : f_z ≥ w}`:
///
/// * A: `V_FB − ⅓ A_FBh w` (`F_B` minus the pyramid of apex 0 under the hover plane);
/// * B: `⅓ (A_FBh + (3√3/4) ℓ_Δ²) h_+ − (√3/4) ℓ_Δ² h_Δ` (`P̄` minus three `P̲`);
/// * C: `⅓ A_FBh h_+` (`P̄` alone);
/// * D: `0`.
///
/// Equals `V_FB · (1 − F₃(S))` (Irwin–Hall, see the module docs). Clamped at 0 against rounding
/// at `S = 3`; zero at `α = 0`. Never panics.
pub fn v_fbh(p: &HexParams) -> f64 {
    let area = hover_area(p);
    let volume = match hover_case(p) {
        HoverCase::A => v_fb(p) - area * p.weight / 3.0,
        HoverCase::B => {
            let terms = pyramid_terms(p);
            let l2 = terms.l_delta * terms.l_delta;
            (area + 0.75 * SQRT_3 * l2) * terms.h_plus / 3.0 - 0.25 * SQRT_3 * l2 * terms.h_delta
        }
        HoverCase::C => area * pyramid_terms(p).h_plus / 3.0,
        HoverCase::D => 0.0,
    };
    volume.max(0.0)
}

#[cfg(test)]
mod tests;
