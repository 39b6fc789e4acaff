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
