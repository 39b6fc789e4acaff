//! Errors a user can cause, each naming the config field, the value and what is allowed.

/// A configuration the simulator refuses, found before the first step.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A value outside its allowed range.
    #[error("{path} = {value}: {allowed}")]
    Invalid {
        /// Dotted path of the field, e.g. `controller.proposed.gains.z.tau`.
        path: String,
        /// The value given, as text.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// Text that is not a config of the right shape (bad JSON, wrong type, unknown field).
    #[error("{path}: {message}")]
    Parse {
        /// Dotted path where parsing failed (`(root)` for the whole document).
        path: String,
        /// The parser's message.
        message: String,
    },
    /// A name not in the catalogue.
    #[error("unknown {what} '{name}': expected one of {allowed}")]
    Unknown {
        /// "scenario" or "controller".
        what: &'static str,
        /// The name given.
        name: String,
        /// The catalogue's names.
        allowed: String,
    },
}

impl ConfigError {
    /// An out-of-range value.
    pub fn invalid(
        path: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            path: path.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
    /// The dotted field path this error concerns.
    pub fn path(&self) -> &str {
        match self {
            Self::Invalid { path, .. } | Self::Parse { path, .. } => path,
            Self::Unknown { what, .. } => what,
        }
    }
}

/// `v` as `T` through serde_path_to_error, or where it failed: the field's
/// dotted path (`rbf_centres.1`, empty at the root; its `[1]` indices written
/// as the dotted `.1` every other message and `--set` use) and serde's message.
pub(crate) fn deserialize_at<T: serde::de::DeserializeOwned>(
    v: &serde_json::Value,
) -> Result<T, (String, String)> {
    serde_path_to_error::deserialize(v).map_err(located)
}

/// [`deserialize_at`]'s error, outside the generic function: compiled once.
fn located(e: serde_path_to_error::Error<serde_json::Error>) -> (String, String) {
    let path = e.path().to_string().replace('[', ".").replace(']', "");
    let path = path.trim_start_matches('.').to_string();
    (path, e.inner().to_string())
}

impl ConfigError {
    /// A parse failure at `path` (from [`deserialize_at`]; `(root)` when empty).
    pub(crate) fn parse_at(path: String, message: String) -> Self {
        Self::Parse {
            path: if path.is_empty() {
                "(root)".into()
            } else {
                path
            },
            message,
        }
    }
}

/// The rules that validation is written with: each failure names the dotted
/// path, the value as the user wrote it and what is allowed.
pub mod rules {
    use super::ConfigError;
    use crate::axes::PerAxis;

    /// What a rule returns.
    pub type R = Result<(), ConfigError>;

    /// A value as users wrote it: plain decimals, scientific notation when tiny or huge.
    pub fn fmt(v: f64) -> String {
        if v.is_nan() {
            "NaN".into()
        } else if v != 0.0 && v.is_finite() && !(1e-4..1e15).contains(&v.abs()) {
            format!("{v:e}")
        } else {
            format!("{v}")
        }
    }

    /// v is finite.
    pub fn finite(path: &str, v: f64) -> R {
        if v.is_finite() {
            Ok(())
        } else {
            Err(ConfigError::invalid(
                path,
                fmt(v),
                "must be a finite number",
            ))
        }
    }

    /// lo ≤ v ≤ hi (inclusive on both ends).
    pub fn within(path: &str, v: f64, lo: f64, hi: f64) -> R {
        finite(path, v)?;
        if v >= lo && v <= hi {
            Ok(())
        } else {
            Err(ConfigError::invalid(
                path,
                fmt(v),
                format!("must be between {} and {}", fmt(lo), fmt(hi)),
            ))
        }
    }

    /// 0 < v ≤ hi.
    pub fn positive(path: &str, v: f64, hi: f64) -> R {
        finite(path, v)?;
        if v > 0.0 && v <= hi {
            Ok(())
        } else {
            Err(ConfigError::invalid(
                path,
                fmt(v),
                format!("must be greater than 0 and at most {}", fmt(hi)),
            ))
        }
    }

    /// `f` on each axis's value, with the axis appended to the path.
    pub fn per_axis<T>(path: &str, p: &PerAxis<T>, mut f: impl FnMut(&str, &T) -> R) -> R {
        p.iter()
            .try_for_each(|(axis, v)| f(&format!("{path}.{axis}"), v))
    }
}
