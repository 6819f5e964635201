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
mod tests {
    use super::*;
    use std::f64::consts::PI;

    type TestResult = Result<(), PolytopeError>;

    /// Closed form vs independent numerical route (the brief's 1e-9 relative).
    const RTOL: f64 = 1e-9;

    fn deg(x: f64) -> f64 {
        x.to_radians()
    }

    /// Hybrid comparison with a failure message naming both values and the difference.
    fn assert_close(what: &str, got: f64, want: f64, rtol: f64, atol: f64) {
        let diff = (got - want).abs();
        let tol = atol + rtol * got.abs().max(want.abs());
        assert!(
            got.is_finite() && want.is_finite() && diff <= tol,
            "{what}: got {got:e}, want {want:e}, |diff| = {diff:e} > tol {tol:e}"
        );
    }

    /// Relative error with a zero-safe denominator (for reporting the worst case of a sweep).
    fn rel_err(got: f64, want: f64) -> f64 {
        let den = got.abs().max(want.abs());
        if den > 0.0 {
            (got - want).abs() / den
        } else {
            0.0
        }
    }

    // ---------------------------------------------------------------------------------------
    // Independent route: H from the spinning axes (2.1), F_B as a parallelepiped, its section.
    // ---------------------------------------------------------------------------------------

    fn rot_z(angle: f64, v: [f64; 3]) -> [f64; 3] {
        let (s, c) = angle.sin_cos();
        [c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]]
    }

    fn rot_x(angle: f64, v: [f64; 3]) -> [f64; 3] {
        let (s, c) = angle.sin_cos();
        [v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]]
    }

    /// (2.1): `z_Pi = R_z((i−1) 60°) R_x((−1)^i α) e₃`, rotor index `i` 1-based.
    fn spin_axis(rotor_idx: usize, alpha: f64) -> [f64; 3] {
        let sign = if rotor_idx.is_multiple_of(2) {
            1.0
        } else {
            -1.0
        };
        let yaw = (rotor_idx as f64 - 1.0) * PI / 3.0;
        rot_z(yaw, rot_x(sign * alpha, [0.0, 0.0, 1.0]))
    }

    /// Generators `ū H_α e_k = ū c_f (z_Pk + z_P(k+3))` (F_α B_α with B_α = [I₃ I₃]ᵀ).
    fn generators(p: &HexParams) -> [[f64; 3]; 3] {
        let mut out = [[0.0; 3]; 3];
        for (k, col) in out.iter_mut().enumerate() {
            let a = spin_axis(k + 1, p.alpha);
            let b = spin_axis(k + 4, p.alpha);
            for r in 0..3 {
                col[r] = p.u_max * p.c_f * (a[r] + b[r]);
            }
        }
        out
    }

    fn det3(cols: &[[f64; 3]; 3]) -> f64 {
        let [a, b, c] = cols;
        a[0] * (b[1] * c[2] - b[2] * c[1]) - b[0] * (a[1] * c[2] - a[2] * c[1])
            + c[0] * (a[1] * b[2] - a[2] * b[1])
    }

    fn cross2(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    }

    /// One chain of Andrew's monotone-chain hull (right turns and collinear points dropped).
    fn half_hull<'a>(pts: impl Iterator<Item = &'a [f64; 2]>) -> Vec<[f64; 2]> {
        let mut chain: Vec<[f64; 2]> = Vec::new();
        for &q in pts {
            while chain.len() >= 2
                && cross2(chain[chain.len() - 2], chain[chain.len() - 1], q) <= 0.0
            {
                chain.pop();
            }
            chain.push(q);
        }
        chain.pop();
        chain
    }

    /// Andrew's monotone chain; counter-clockwise, collinear and duplicate points dropped.
    fn convex_hull(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
        pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        if pts.len() < 3 {
            return pts;
        }
        let mut hull = half_hull(pts.iter());
        hull.extend(half_hull(pts.iter().rev()));
        hull
    }

    /// Section of the parallelepiped `Σ ε_k g_k`, `ε ∈ [0,1]³`, with the plane `f_z = z`:
    /// intersect its 12 edges with the plane and take the 2-D hull.
    fn section_polygon(p: &HexParams, z: f64) -> Vec<[f64; 2]> {
        let g = generators(p);
        let corner = |bits: usize| -> [f64; 3] {
            let mut v = [0.0; 3];
            for (k, gk) in g.iter().enumerate() {
                if bits & (1 << k) != 0 {
                    for r in 0..3 {
                        v[r] += gk[r];
                    }
                }
            }
            v
        };
        let mut pts = Vec::new();
        for bits in 0..8 {
            for j in 0..3 {
                if bits & (1 << j) != 0 {
                    continue;
                }
                let (pa, pb) = (corner(bits), corner(bits | (1 << j)));
                let (da, db) = (pa[2] - z, pb[2] - z);
                if da * db <= 0.0 && (da - db).abs() > f64::MIN_POSITIVE {
                    let lambda = da / (da - db);
                    pts.push([
                        pa[0] + lambda * (pb[0] - pa[0]),
                        pa[1] + lambda * (pb[1] - pa[1]),
                    ]);
                }
            }
        }
        convex_hull(pts)
    }

    fn signed_area(poly: &[[f64; 2]]) -> f64 {
        let n = poly.len();
        (0..n)
            .map(|j| {
                let (a, b) = (poly[j], poly[(j + 1) % n]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f64>()
            * 0.5
    }

    fn dist_origin_to_segment(a: [f64; 2], b: [f64; 2]) -> f64 {
        let d = [b[0] - a[0], b[1] - a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        let lambda = if len2 > 0.0 {
            (-(a[0] * d[0] + a[1] * d[1]) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (a[0] + lambda * d[0]).hypot(a[1] + lambda * d[1])
    }

    /// Radii (docs/decisions.md) of a CCW convex polygon: nearest edge (0 if the origin is outside),
    /// farthest vertex.
    fn polygon_radii(poly: &[[f64; 2]]) -> (f64, f64) {
        let n = poly.len();
        let r_o = poly.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max);
        let inside = (0..n).all(|j| cross2(poly[j], poly[(j + 1) % n], [0.0, 0.0]) >= 0.0);
        let r_i = if inside {
            (0..n)
                .map(|j| dist_origin_to_segment(poly[j], poly[(j + 1) % n]))
                .fold(f64::INFINITY, f64::min)
        } else {
            0.0
        };
        (r_i, r_o)
    }

    /// `1 − F₃(s)`, the Irwin–Hall survival function of the sum of three U(0, 1).
    fn irwin_hall_3_survival(s: f64) -> f64 {
        if s <= 0.0 {
            1.0
        } else if s <= 1.0 {
            1.0 - s * s * s / 6.0
        } else if s <= 2.0 {
            1.0 - (-2.0 * s * s * s + 9.0 * s * s - 9.0 * s + 3.0) / 6.0
        } else if s <= 3.0 {
            (3.0 - s).powi(3) / 6.0
        } else {
            0.0
        }
    }

    /// `∫_w^{h_max} A(z) dz` with Simpson's rule on the pieces between vertex heights (the
    /// section area is quadratic on each, so Simpson is exact up to rounding).
    fn extra_hover_volume_by_slices(p: &HexParams) -> f64 {
        let step = generators(p)[0][2]; // vertical extent of one generator, 2 c_f c ū
        let top = 3.0 * step;
        let mut knots = vec![p.weight];
        knots.extend(
            [step, 2.0 * step]
                .into_iter()
                .filter(|&z| z > p.weight && z < top),
        );
        knots.push(top);
        let area_at = |z: f64| signed_area(&section_polygon(p, z));
        knots
            .windows(2)
            .filter(|w| w[1] > w[0])
            .map(|w| {
                let (z0, z1) = (w[0], w[1]);
                (z1 - z0) / 6.0 * (area_at(z0) + 4.0 * area_at(0.5 * (z0 + z1)) + area_at(z1))
            })
            .sum()
    }

    /// Platforms spanning all four cases at different angles: (c_f, ū, weight).
    const PLATFORMS: [(f64, f64, f64); 5] = [
        (1.5e-3, 11_664.0, 3.5 * 9.81), // Table 2.1: A < 11.1° < B < 60.6° < C < 70.9° < D
        (1.5e-3, 11_664.0, 9.81),       // light: A up to 73.7°
        (1.5e-3, 11_664.0, 5.0 * 9.81), // no case A
        (1.5e-3, 11_664.0, 8.0 * 9.81), // only C and D
        (8.5e-6, 1.2e6, 1.2 * 9.81),    // different actuator scale
    ];

    /// `(platform, α)` for α = 0.5°, 1.0°, …, 89.5°.
    fn sweep() -> impl Iterator<Item = Result<HexParams, PolytopeError>> {
        PLATFORMS.into_iter().flat_map(|(c_f, u_max, weight)| {
            (1..180).map(move |j| HexParams::new(c_f, u_max, weight, deg(0.5 * j as f64)))
        })
    }

    // ---------------------------------------------------------------------------------------
    // Tests.
    // ---------------------------------------------------------------------------------------

    #[test]
    fn h_matrix_matches_rotor_axes_and_volume_matches_determinant() -> TestResult {
        for p in sweep() {
            let p = p?;
            let g = generators(&p);
            let h = h_matrix(&p);
            let scale = p.c_f * p.u_max;
            for (k, gk) in g.iter().enumerate() {
                for r in 0..3 {
                    // Entries are O(c_f ū); compare with an absolute tolerance at that scale.
                    assert_close("ū H_α entry", p.u_max * h[r][k], gk[r], 0.0, 1e-14 * scale);
                }
            }
            assert_close("V_FB vs |det(ū H)|", v_fb(&p), det3(&g).abs(), RTOL, 0.0);
        }
        Ok(())
    }

    #[test]
    fn v_fb_maximum_is_at_atan_sqrt2() -> TestResult {
        // d/dα (c s²) = 0 ⇔ tan² α = 2: the thesis's "maximum near 55°" is 54.7356°.
        let best = 2.0_f64.sqrt().atan();
        let p0 = HexParams::table_2_1(best, THESIS_GRAVITY)?;
        for delta in [-1e-3, 1e-3] {
            let p = HexParams::table_2_1(best + delta, THESIS_GRAVITY)?;
            assert!(v_fb(&p) < v_fb(&p0), "V_FB not maximal at atan √2");
        }
        Ok(())
    }

    #[test]
    fn section_matches_closed_forms_in_every_case() -> TestResult {
        let mut counts = [0_usize; 4];
        let mut worst = [0.0_f64; 4]; // area, r_i, r_o, vertices
        for p in sweep() {
            let p = p?;
            let case = hover_case(&p);
            let poly = section_polygon(&p, p.weight);
            let verts = hover_vertices(&p);
            assert_eq!(verts.len(), case.vertex_count());
            let idx = match case {
                HoverCase::A => 0,
                HoverCase::B => 1,
                HoverCase::C => 2,
                HoverCase::D => 3,
            };
            counts[idx] += 1;
            if case == HoverCase::D {
                assert!(poly.is_empty(), "case D but the section is {poly:?}");
                assert!(hover_radii(&p).is_none());
                assert_close("area in D", hover_area(&p), 0.0, 0.0, 0.0);
                continue;
            }
            let area_ref = signed_area(&poly);
            let area = hover_area(&p);
            assert_close("A_FBh (2.11) vs section", area, area_ref, RTOL, 0.0);
            // (2.10) on the returned vertices: same area, and counter-clockwise (signed > 0).
            assert_close("(2.10) vs (2.11)", shoelace_area(&verts), area, RTOL, 0.0);
            assert_close(
                "signed (2.10) vs (2.11)",
                signed_area(&verts),
                area,
                RTOL,
                0.0,
            );
            worst[0] = worst[0].max(rel_err(area, area_ref));

            let (ri_ref, ro_ref) = polygon_radii(&poly);
            let Some((r_i, r_o)) = hover_radii(&p) else {
                panic!("radii missing in case {case:?}");
            };
            assert_close("r_i vs nearest edge", r_i, ri_ref, RTOL, 0.0);
            assert_close("r_o vs farthest vertex", r_o, ro_ref, RTOL, 0.0);
            worst[1] = worst[1].max(rel_err(r_i, ri_ref));
            worst[2] = worst[2].max(rel_err(r_o, ro_ref));

            // Vertex sets agree both ways, to RTOL of the polygon's size.
            let tol = RTOL * ro_ref;
            let near = |a: [f64; 2], set: &[[f64; 2]]| {
                set.iter()
                    .map(|b| (a[0] - b[0]).hypot(a[1] - b[1]))
                    .fold(f64::INFINITY, f64::min)
            };
            for &v in &verts {
                let d = near(v, &poly);
                worst[3] = worst[3].max(d / ro_ref);
                assert!(
                    d <= tol,
                    "{case:?} α = {}: vertex {v:?} not in section",
                    p.alpha
                );
            }
            for &v in &poly {
                assert!(near(v, &verts) <= tol, "section vertex {v:?} missing");
            }
        }
        eprintln!(
            "sweep cases A/B/C/D = {counts:?}; worst rel err area/r_i/r_o/vertex = {worst:?}"
        );
        assert!(
            counts.iter().all(|&n| n >= 20),
            "too few samples per case: {counts:?}"
        );
        Ok(())
    }

    #[test]
    fn v_fbh_matches_irwin_hall_and_slice_integration() -> TestResult {
        let mut worst = [0.0_f64; 2];
        for p in sweep() {
            let p = p?;
            let s = hover_load_ratio(&p);
            let expected_case = if s <= 1.0 {
                HoverCase::A
            } else if s <= 2.0 {
                HoverCase::B
            } else if s <= 3.0 {
                HoverCase::C
            } else {
                HoverCase::D
            };
            assert_eq!(hover_case(&p), expected_case, "case vs S = {s}");
            let closed = v_fbh(&p);
            let by_cdf = v_fb(&p) * irwin_hall_3_survival(s);
            let by_slices = extra_hover_volume_by_slices(&p);
            assert_close("(2.12) vs Irwin–Hall", closed, by_cdf, RTOL, 0.0);
            assert_close("(2.12) vs slices", closed, by_slices, RTOL, 0.0);
            worst[0] = worst[0].max(rel_err(closed, by_cdf));
            worst[1] = worst[1].max(rel_err(closed, by_slices));
        }
        eprintln!("worst rel err V_FBh vs Irwin–Hall / slices = {worst:?}");
        Ok(())
    }

    #[test]
    fn psi_is_the_angle_between_a_generator_and_e3() -> TestResult {
        for p in sweep() {
            let p = p?;
            let g = generators(&p)[0];
            let norm = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
            let psi_ref = (g[2] / norm).clamp(-1.0, 1.0).acos();
            // acos near 1 loses half the digits at small α; compare tangents instead there.
            let terms = pyramid_terms(&p);
            assert_close("tan ψ", terms.psi.tan(), g[0].hypot(g[1]) / g[2], RTOL, 0.0);
            assert_close("ψ", terms.psi, psi_ref, 1e-7, 1e-7);
            assert_close(
                "edge length 2 c_f ū",
                norm,
                2.0 * p.c_f * p.u_max,
                RTOL,
                0.0,
            );
        }
        Ok(())
    }

    #[test]
    fn case_boundaries_bracket_the_cases() -> TestResult {
        for (c_f, u_max, weight) in PLATFORMS {
            let b = case_boundaries(c_f, u_max, weight);
            assert!(b[0] <= b[1] && b[1] <= b[2] && b[2] < FRAC_PI_2, "{b:?}");
            // Just inside each interval (1e-9 rad away from a boundary) the case is as documented.
            let eps = 1e-9;
            let at = |a: f64| HexParams::new(c_f, u_max, weight, a).map(|p| hover_case(&p));
            let cases = [HoverCase::A, HoverCase::B, HoverCase::C, HoverCase::D];
            for (j, &bound) in b.iter().enumerate() {
                if bound > eps {
                    assert_eq!(at(bound - eps)?, cases[j], "below boundary {j}");
                }
                // Above a boundary the next case holds, unless it is empty (next boundary equal).
                if b.get(j + 1).is_none_or(|&next| next > bound + eps) {
                    assert_eq!(at(bound + eps)?, cases[j + 1], "above boundary {j}");
                }
            }
        }
        // Clamping: w > 2 c_f ū ⇒ no case A; w > 6 c_f ū ⇒ only D.
        let b = case_boundaries(1.0, 1.0, 3.0);
        assert_close("α_AB clamped", b[0], 0.0, 0.0, 0.0);
        assert_close("α_BC", b[1], 0.75_f64.acos(), RTOL, 0.0);
        let b = case_boundaries(1.0, 1.0, 7.0);
        assert!(b.iter().all(|&x| x.abs() <= 0.0), "{b:?}");
        assert_eq!(
            hover_case(&HexParams::new(1.0, 1.0, 7.0, 0.0)?),
            HoverCase::D
        );
        Ok(())
    }

    #[test]
    fn closed_forms_are_continuous_across_case_boundaries() -> TestResult {
        // Across each boundary the formulas switch; the values must not jump.
        let eps = 1e-8;
        for (c_f, u_max, weight) in PLATFORMS {
            for bound in case_boundaries(c_f, u_max, weight) {
                if bound <= eps {
                    continue;
                }
                let lo = HexParams::new(c_f, u_max, weight, bound - eps)?;
                let hi = HexParams::new(c_f, u_max, weight, bound + eps)?;
                let k = c_f * u_max;
                // Derivatives are at most O(10 k^n) per radian here, so a 2e-8 rad step moves the
                // values by ≲ 1e-6 k^n; a wrong branch would jump by O(k^n).
                assert_close("area", hover_area(&lo), hover_area(&hi), 0.0, 1e-5 * k * k);
                assert_close("V_FBh", v_fbh(&lo), v_fbh(&hi), 0.0, 1e-5 * k * k * k);
                let r_lo = hover_radii(&lo).unwrap_or((0.0, 0.0));
                let r_hi = hover_radii(&hi).unwrap_or((0.0, 0.0));
                assert_close("r_i", r_lo.0, r_hi.0, 0.0, 1e-5 * k);
                assert_close("r_o", r_lo.1, r_hi.1, 0.0, 1e-5 * k);
            }
        }
        Ok(())
    }

    #[test]
    fn inner_radius_peaks_at_the_regular_hexagon() -> TestResult {
        // §2.5: r_i is largest in case B where the hexagon is regular, i.e. S = 3/2.
        let p = HexParams::table_2_1(0.0, THESIS_GRAVITY)?;
        let alpha_regular = (p.weight / (3.0 * p.c_f * p.u_max)).acos();
        let peak = HexParams {
            alpha: alpha_regular,
            ..p
        };
        let Some((ri_peak, _)) = hover_radii(&peak) else {
            panic!("no radii at the regular hexagon");
        };
        for delta in [-1e-3, 1e-3] {
            let q = HexParams {
                alpha: alpha_regular + delta,
                ..p
            };
            let ri = hover_radii(&q).map_or(0.0, |r| r.0);
            assert!(ri < ri_peak, "r_i not maximal at S = 3/2");
        }
        // Regular: all six edges equal.
        let v = hover_vertices(&peak);
        let lens: Vec<f64> = (0..6)
            .map(|j| (v[j][0] - v[(j + 1) % 6][0]).hypot(v[j][1] - v[(j + 1) % 6][1]))
            .collect();
        for len in &lens {
            assert_close("regular hexagon edge", *len, lens[0], RTOL, 0.0);
        }
        Ok(())
    }

    // -- Table 2.3 --------------------------------------------------------------------------

    const TABLE_2_3_ALPHA_DEG: [f64; 5] = [42.0, 49.5, 54.5, 55.0, 60.5];
    const PRINTED_V_FB: [f64; 5] = [37039.0, 41802.0, 42843.0, 42843.0, 41523.0];
    const PRINTED_A_FBH: [f64; 5] = [1022.0, 1379.0, 1505.0, 1506.0, 1222.0];
    const PRINTED_R_O: [f64; 5] = [20.71, 23.05, 25.26, 25.55, 30.34];
    const PRINTED_R_I: [f64; 5] = [15.46, 19.81, 18.66, 18.48, 15.34];
    const PRINTED_V_FBH: [f64; 5] = [23450.0, 20577.0, 15441.0, 14802.0, 7089.0];

    /// Whether `value` rounded to `decimals` places gives the printed cell.
    fn rounds_to(value: f64, printed: f64, decimals: i32) -> bool {
        let scale = 10_f64.powi(decimals);
        ((value * scale).round() - (printed * scale).round()).abs() < 0.5
    }

    fn table_2_3(g: f64) -> Result<[[f64; 5]; 5], PolytopeError> {
        let mut rows = [[0.0; 5]; 5];
        for (j, a) in TABLE_2_3_ALPHA_DEG.into_iter().enumerate() {
            let p = HexParams::table_2_1(deg(a), g)?;
            assert_eq!(hover_case(&p), HoverCase::B, "Table 2.3 is all case B");
            let (r_i, r_o) = hover_radii(&p).unwrap_or((f64::NAN, f64::NAN));
            rows[0][j] = v_fb(&p);
            rows[1][j] = hover_area(&p);
            rows[2][j] = r_o;
            rows[3][j] = r_i;
            rows[4][j] = v_fbh(&p);
        }
        Ok(rows)
    }

    #[test]
    fn table_2_3_geometry_rows_match_print_with_g_9_81() -> TestResult {
        let rows = table_2_3(THESIS_GRAVITY)?;
        let g0 = table_2_3(STANDARD_GRAVITY)?;
        let names = ["V_FB", "A_FBh", "r_o", "r_i", "V_FBh"];
        for (name, (r81, r0)) in names.iter().zip(rows.iter().zip(g0.iter())) {
            eprintln!("{name:>6} g=9.81: {r81:10.3?}\n{name:>6} g=g0  : {r0:10.3?}");
        }
        for j in 0..5 {
            assert!(
                rounds_to(rows[0][j], PRINTED_V_FB[j], 0),
                "V_FB col {j}: {}",
                rows[0][j]
            );
            assert!(
                rounds_to(rows[2][j], PRINTED_R_O[j], 2),
                "r_o col {j}: {}",
                rows[2][j]
            );
            assert!(
                rounds_to(rows[3][j], PRINTED_R_I[j], 2),
                "r_i col {j}: {}",
                rows[3][j]
            );
            // A_FBh at 60.5° is the one cell that matches no gravity (see the regression test).
            if j != 4 {
                assert!(
                    rounds_to(rows[1][j], PRINTED_A_FBH[j], 0),
                    "A col {j}: {}",
                    rows[1][j]
                );
            }
        }
        Ok(())
    }

    #[test]
    fn table_2_3_v_fbh_row_matches_standard_gravity_not_9_81() -> TestResult {
        let g0 = table_2_3(STANDARD_GRAVITY)?;
        let g81 = table_2_3(THESIS_GRAVITY)?;
        for j in 0..5 {
            assert!(
                rounds_to(g0[4][j], PRINTED_V_FBH[j], 0),
                "g0 col {j}: {}",
                g0[4][j]
            );
            assert!(
                !rounds_to(g81[4][j], PRINTED_V_FBH[j], 0),
                "9.81 col {j}: {}",
                g81[4][j]
            );
        }
        Ok(())
    }

    #[test]
    fn regression_table_2_3_area_at_60_5_deg_is_off_by_one() -> TestResult {
        // Printed 1222; 9.81 gives 1222.504 (→ 1223) and g0 gives 1224.119 (→ 1224).
        let a81 = hover_area(&HexParams::table_2_1(deg(60.5), THESIS_GRAVITY)?);
        let a0 = hover_area(&HexParams::table_2_1(deg(60.5), STANDARD_GRAVITY)?);
        assert_close("A(60.5°, 9.81)", a81, 1222.504, 0.0, 1e-3);
        assert_close("A(60.5°, g0)", a0, 1224.119, 0.0, 1e-3);
        assert!(!rounds_to(a81, PRINTED_A_FBH[4], 0) && !rounds_to(a0, PRINTED_A_FBH[4], 0));
        assert_close("printed vs 9.81", PRINTED_A_FBH[4], a81, 0.0, 0.51);
        Ok(())
    }

    #[test]
    fn regression_printed_vertex_order_breaks_shoelace_in_case_b() -> TestResult {
        let p = HexParams::table_2_1(deg(42.0), THESIS_GRAVITY)?;
        let v = hover_vertices(&p); // [P1, P5, P6, P3, P4, P2]
        let printed_order = [v[0], v[5], v[3], v[4], v[1], v[2]]; // P1 … P6
        assert_close("cyclic order", shoelace_area(&v), 1022.289, 0.0, 1e-3);
        assert_close(
            "printed order",
            shoelace_area(&printed_order),
            328.950,
            0.0,
            1e-3,
        );
        Ok(())
    }

    // -- Degenerate and malformed inputs ----------------------------------------------------

    #[test]
    fn new_rejects_malformed_input() {
        let ok = (1.5e-3, 11_664.0, 34.335, 0.5);
        let bad_values = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        for bad in bad_values {
            for field in 0..4 {
                let mut v = [ok.0, ok.1, ok.2, ok.3];
                v[field] = bad;
                let err = HexParams::new(v[0], v[1], v[2], v[3]);
                assert!(
                    matches!(err, Err(PolytopeError::NonFinite { .. })),
                    "field {field} = {bad}: {err:?}"
                );
            }
        }
        for (c_f, u_max, weight, alpha, field) in [
            (0.0, 1.0, 1.0, 0.5, "c_f"),
            (-1.0, 1.0, 1.0, 0.5, "c_f"),
            (1.0, 0.0, 1.0, 0.5, "u_max"),
            (1.0, 1.0, -0.0, 0.5, "weight"),
            (1.0, 1.0, 1.0, -1e-12, "alpha"),
            (1.0, 1.0, 1.0, FRAC_PI_2, "alpha"),
            (1.0, 1.0, 1.0, 2.0, "alpha"),
            (1e200, 1e200, 1.0, 0.5, "c_f * u_max"),
            (1e60, 1e60, 1.0, 0.5, "c_f * u_max"),
        ] {
            match HexParams::new(c_f, u_max, weight, alpha) {
                Err(PolytopeError::OutOfRange { field: f, .. }) => assert_eq!(f, field),
                other => panic!("expected OutOfRange for {field}, got {other:?}"),
            }
        }
        let err = HexParams::from_mass(1.0, 1.0, 1.0, f64::NAN, 0.5);
        assert!(matches!(
            err,
            Err(PolytopeError::NonFinite { field: "g", .. })
        ));
        let msg =
            HexParams::new(1.0, 1.0, 1.0, 2.0).map_or_else(|e| e.to_string(), |_| String::new());
        assert!(
            msg.contains("alpha") && msg.contains("out of range"),
            "{msg}"
        );
    }

    fn assert_all_finite(p: &HexParams) {
        let terms = pyramid_terms(p);
        let scalars = [
            v_fb(p),
            hover_area(p),
            v_fbh(p),
            terms.h_max,
            terms.h_plus,
            terms.h_delta,
            terms.psi,
            terms.a,
            terms.l_delta,
            terms.area_delta,
            terms.v_delta,
        ];
        assert!(scalars.iter().all(|x| x.is_finite()), "{p:?}: {scalars:?}");
        assert!(
            v_fb(p) >= 0.0 && hover_area(p) >= 0.0 && v_fbh(p) >= 0.0,
            "{p:?}"
        );
        assert!(
            hover_vertices(p).iter().flatten().all(|x| x.is_finite()),
            "{p:?}"
        );
        if let Some((r_i, r_o)) = hover_radii(p) {
            assert!(r_i.is_finite() && r_o.is_finite() && r_i <= r_o, "{p:?}");
        }
        let s = hover_load_ratio(p);
        assert!(!s.is_nan() && s >= 0.0, "{p:?}: S = {s}");
        let b = case_boundaries(p.c_f, p.u_max, p.weight);
        assert!(b.iter().all(|x| x.is_finite()), "{p:?}: {b:?}");
    }

    #[test]
    fn alpha_zero_gives_exact_zeros() -> TestResult {
        let p = HexParams::table_2_1(0.0, THESIS_GRAVITY)?;
        assert_all_finite(&p);
        assert_eq!(hover_case(&p), HoverCase::A);
        assert_close("V_FB(0)", v_fb(&p), 0.0, 0.0, 0.0);
        assert_close("A(0)", hover_area(&p), 0.0, 0.0, 0.0);
        assert_close("V_FBh(0)", v_fbh(&p), 0.0, 0.0, 0.0);
        assert_eq!(
            hover_radii(&p).map(|(a, b)| a.abs() + b.abs() <= 0.0),
            Some(true)
        );
        assert!(hover_vertices(&p).iter().flatten().all(|x| x.abs() <= 0.0));
        // A heavy collinear platform at α = 0 is case B but still all zeros.
        let heavy = HexParams::new(1.5e-3, 11_664.0, 50.0, 0.0)?;
        assert_eq!(hover_case(&heavy), HoverCase::B);
        assert_all_finite(&heavy);
        assert_close("V_FBh(0) heavy", v_fbh(&heavy), 0.0, 0.0, 0.0);
        Ok(())
    }

    #[test]
    fn extreme_parameters_never_give_non_finite_results() -> TestResult {
        let alphas = [0.0, 1e-300, 1e-8, 0.5, 1.5, FRAC_PI_2.next_down()];
        let magnitudes = [1e-300, 1e-10, 1.0, 1e10, 1e50, 1e100];
        let weights = [1e-300, 1e-10, 1.0, 1e10, 1e300, f64::MAX];
        let mut accepted = 0;
        for &c_f in &magnitudes {
            for &u_max in &magnitudes {
                for &weight in &weights {
                    for &alpha in &alphas {
                        if let Ok(p) = HexParams::new(c_f, u_max, weight, alpha) {
                            accepted += 1;
                            assert_all_finite(&p);
                        }
                    }
                }
            }
        }
        assert!(accepted > 1000, "only {accepted} accepted");
        // Just below 90° the Table 2.1 platform cannot hover.
        let p = HexParams::table_2_1(FRAC_PI_2.next_down(), THESIS_GRAVITY)?;
        assert_eq!(hover_case(&p), HoverCase::D);
        assert!(hover_vertices(&p).is_empty() && hover_radii(&p).is_none());
        Ok(())
    }

    #[test]
    fn hand_built_nan_params_do_not_panic() {
        let p = HexParams {
            c_f: f64::NAN,
            u_max: 1.0,
            weight: 1.0,
            alpha: f64::NAN,
        };
        assert!(p.validate().is_err());
        assert_eq!(hover_case(&p), HoverCase::D);
        assert!(hover_vertices(&p).is_empty() && hover_radii(&p).is_none());
        let _ = (v_fb(&p), hover_area(&p), v_fbh(&p), pyramid_terms(&p));
        let _ = case_boundaries(f64::NAN, -1.0, 0.0);
    }
}
