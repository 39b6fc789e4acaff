//! The recorded trace: named columns of f64, one row every `record_every` steps.

use crate::axes::AXES;
use serde::ser::{Serialize, SerializeMap, Serializer};

/// Trace column names, in order. Per-axis groups are in loop order x, y, z, φ, θ, ψ.
///
/// - `t`; the six positions/angles `x … psi`; their rates `x_dot … psi_dot`;
/// - references `x_ref … psi_ref` (φ, θ: the Eq. 7 commands φd, θd of the same step),
///   and the derivatives `phi_ref_dot`, `theta_ref_dot` the attitude loops used;
/// - plant inputs commanded and applied: `u1_cmd, u1, …, u4_cmd, u4`, and the
///   virtual inputs `ux_cmd, ux, uy_cmd, uy`;
/// - `lam_*` (λ used in u), `dhat_*` (RBF estimate Δ̂ used in u), `delta_*`
///   (the true disturbance Δ at t), `theta_norm_*` (‖θ̂‖ at t), `filter_*`
///   (the Eq. 16 filter state a after the step's update).
pub fn column_names() -> Vec<String> {
    let mut v = vec!["t".to_string()];
    v.extend(AXES.iter().map(|a| a.to_string()));
    v.extend(AXES.iter().map(|a| format!("{a}_dot")));
    v.extend(AXES.iter().map(|a| format!("{a}_ref")));
    v.push("phi_ref_dot".into());
    v.push("theta_ref_dot".into());
    for u in ["u1", "u2", "u3", "u4", "ux", "uy"] {
        v.push(format!("{u}_cmd"));
        v.push(u.to_string());
    }
    for group in ["lam", "dhat", "delta", "theta_norm", "filter"] {
        v.extend(AXES.iter().map(|a| format!("{group}_{a}")));
    }
    v
}

/// Number of trace columns.
pub const COLUMNS: usize = 1 + 6 * 3 + 2 + 12 + 6 * 5;

/// Named columns of equal length.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    names: Vec<String>,
    cols: Vec<Vec<f64>>,
}

impl Trace {
    /// A trace from row-major samples (`COLUMNS` values per row, in column
    /// order): the step loop appends whole rows, one copy each, and the
    /// columns are formed once at the end.
    pub(crate) fn from_rows(rows: &[f64]) -> Self {
        let names = column_names();
        debug_assert_eq!(names.len(), COLUMNS);
        let cols = (0..COLUMNS)
            .map(|c| rows.iter().skip(c).step_by(COLUMNS).copied().collect())
            .collect();
        Self { names, cols }
    }

    /// Column names in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// A column by name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.cols[i].as_slice())
    }

    /// All columns, in the order of [`Trace::names`].
    pub fn columns(&self) -> &[Vec<f64>] {
        &self.cols
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.cols.first().map_or(0, Vec::len)
    }

    /// True when no row was recorded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Keeps only the columns whose names `keep` accepts.
    pub fn retain(&mut self, mut keep: impl FnMut(&str) -> bool) {
        let mut names = Vec::new();
        let mut cols = Vec::new();
        for (n, c) in self.names.drain(..).zip(self.cols.drain(..)) {
            if keep(&n) {
                names.push(n);
                cols.push(c);
            }
        }
        self.names = names;
        self.cols = cols;
    }

    /// CSV text: a header row of names, then one line per row. Numbers are
    /// printed in Rust's shortest round-trip form, so they parse back to the
    /// same bits.
    pub fn to_csv(&self) -> String {
        let mut out = self.names.join(",");
        out.push('\n');
        for r in 0..self.len() {
            for (i, c) in self.cols.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&format!("{:?}", c[r]));
            }
            out.push('\n');
        }
        out
    }
}

impl Serialize for Trace {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.names.len()))?;
        for (n, c) in self.names.iter().zip(&self.cols) {
            m.serialize_entry(n, c)?;
        }
        m.end()
    }
}

/// A 64-bit FNV-1a-style digest taken a 64-bit word at a time: small, fast and
/// identical on every target. (It only needs to notice a changed bit, not
/// resist an adversary, so no crate.)
#[derive(Clone, Copy, Debug)]
pub struct Fnv64(u64);

impl Default for Fnv64 {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv64 {
    const PRIME: u64 = 0x0100_0000_01b3;
    /// Feeds one word.
    #[inline(always)]
    pub fn word(&mut self, w: u64) {
        self.0 = (self.0 ^ w).wrapping_mul(Self::PRIME);
    }
    /// Feeds bytes, one word per byte.
    pub fn bytes(&mut self, b: &[u8]) {
        b.iter().for_each(|x| self.word(u64::from(*x)));
    }
    /// Feeds an f64's exact bits; every NaN as one canonical NaN, because Wasm
    /// leaves a NaN's sign and payload to the machine it runs on.
    #[inline(always)]
    pub fn f64(&mut self, v: f64) {
        self.word(if v.is_nan() {
            f64::NAN.to_bits()
        } else {
            v.to_bits()
        });
    }
    /// The digest as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::Fnv64;

    /// NaNs of any sign or payload hash alike; other bits (even −0 against +0) do not.
    #[test]
    fn digest_canonicalises_nan() {
        let h = |v: f64| {
            let mut f = Fnv64::default();
            f.f64(v);
            f.hex()
        };
        let odd = f64::from_bits(0xfff8_0000_0000_0001);
        assert!(odd.is_nan());
        assert_eq!(h(f64::NAN), h(-f64::NAN));
        assert_eq!(h(f64::NAN), h(odd));
        assert_ne!(h(0.0), h(-0.0));
        assert_ne!(h(1.0), h(f64::NAN));
    }
}
