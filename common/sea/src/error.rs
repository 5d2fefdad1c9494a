//! Errors of the sea simulator. Every configuration error names the offending key
//! (`channel[1].correlation.sigma`) so the operator can fix the file without guessing.

use swellcast_csv::InputError;

#[derive(Debug, thiserror::Error)]
pub enum SeaError {
    /// A key of the sea configuration is missing, of the wrong type or out of range.
    #[error("{key}: {message}")]
    Config { key: String, message: String },
    /// The TOML text itself does not parse.
    #[error("{0}")]
    Toml(String),
    /// A table or recorded CSV file named by the configuration is unreadable or malformed.
    #[error("{0}")]
    Input(#[from] InputError),
    /// The correlation sequence is not positive definite, even after the largest diagonal
    /// correction we are willing to apply (so it is not a correlation at all).
    #[error("{key}: correlation is not positive definite ({message})")]
    NotPositiveDefinite { key: String, message: String },
}

impl SeaError {
    pub fn config(key: impl Into<String>, message: impl Into<String>) -> Self {
        SeaError::Config {
            key: key.into(),
            message: message.into(),
        }
    }
}
