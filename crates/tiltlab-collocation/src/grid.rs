//! Axis-aligned boxes Ω ⊂ ℝⁿ and their regular tensor grids (node sets and evaluation sets).

use nalgebra::DVector;

use crate::CollocationError;

/// The box Ω = [lower₁, upper₁] × … × [lowerₙ, upperₙ] (units of the state).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxDomain {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl BoxDomain {
    /// The box with the given corners.
    ///
    /// # Errors
    /// [`CollocationError::Dimension`] if the corners differ in length or are empty;
    /// [`CollocationError::BadParameter`] for non-finite corners or lower_i ≥ upper_i.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self, CollocationError> {
        if lower.is_empty() || lower.len() != upper.len() {
            return Err(CollocationError::Dimension {
                what: "box corners",
                expected: lower.len().max(1),
                got: upper.len(),
            });
        }
        for (l, u) in lower.iter().zip(&upper) {
            if !(l.is_finite() && u.is_finite()) {
                return Err(CollocationError::BadParameter {
                    name: "box corner",
                    value: if l.is_finite() { *u } else { *l },
                    why: "corners must be finite",
                });
            }
            if l >= u {
                return Err(CollocationError::BadParameter {
                    name: "box width",
                    value: u - l,
                    why: "each side must have upper > lower",
                });
            }
        }
        Ok(Self { lower, upper })
    }

    /// The cube [−a, a]^dim.
    ///
    /// # Errors
    /// As [`BoxDomain::new`].
    pub fn cube(half_width: f64, dim: usize) -> Result<Self, CollocationError> {
        Self::new(vec![-half_width; dim], vec![half_width; dim])
    }

    /// The dimension n.
    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    /// Lower corner.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper corner.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Whether x lies in the closed box.
    pub fn contains(&self, x: &DVector<f64>) -> bool {
        x.len() == self.dim()
            && x.iter()
                .zip(self.lower.iter().zip(&self.upper))
                .all(|(v, (l, u))| *l <= *v && *v <= *u)
    }

    /// Grid spacing per axis of [`BoxDomain::grid`] with `per_axis` points per axis.
    pub fn spacing(&self, per_axis: usize) -> Vec<f64> {
        let d = per_axis.saturating_sub(1).max(1) as f64;
        self.lower
            .iter()
            .zip(&self.upper)
            .map(|(l, u)| (u - l) / d)
            .collect()
    }

    /// The regular grid with `per_axis` ≥ 2 points per axis including the faces, the first
    /// coordinate varying slowest (row-major in (x₁, x₂, …)).
    ///
    /// # Errors
    /// [`CollocationError::BadParameter`] for `per_axis` < 2 or a grid too large to count.
    pub fn grid(&self, per_axis: usize) -> Result<Vec<DVector<f64>>, CollocationError> {
        if per_axis < 2 {
            return Err(CollocationError::BadParameter {
                name: "per_axis",
                value: per_axis as f64,
                why: "a grid needs at least 2 points per axis",
            });
        }
        let n = self.dim();
        let total = u32::try_from(n)
            .ok()
            .and_then(|e| per_axis.checked_pow(e))
            .filter(|t| *t <= 1 << 26)
            .ok_or(CollocationError::BadParameter {
                name: "per_axis",
                value: per_axis as f64,
                why: "the grid would exceed 2^26 points",
            })?;
        let h = self.spacing(per_axis);
        let mut out = Vec::with_capacity(total);
        let mut idx = vec![0usize; n];
        for _ in 0..total {
            out.push(DVector::from_iterator(
                n,
                (0..n).map(|a| {
                    if idx[a] + 1 == per_axis {
                        self.upper[a]
                    } else {
                        self.lower[a] + idx[a] as f64 * h[a]
                    }
                }),
            ));
            for a in (0..n).rev() {
                idx[a] += 1;
                if idx[a] < per_axis {
                    break;
                }
                idx[a] = 0;
            }
        }
        Ok(out)
    }
}
