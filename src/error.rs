//! The crate's one error type.
//!
//! Variants keep "your input is wrong" ([`Error::Invalid`], [`Error::Data`]) apart from "the
//! numbers do not allow an answer" ([`Error::Numerical`], [`Error::NoSolution`]) and from "this
//! is our bug" ([`Error::Internal`]). Messages are lowercase and name the field the user typed.

/// Result alias used throughout the crate.
pub type Result<T> = std::result::Result<T, Error>;

/// Everything that can go wrong, with a message meant for the person who typed the input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A configuration or input field is out of range or malformed.
    #[error("{field} {message}")]
    Invalid {
        /// Path of the offending field, as the user wrote it (`experiment.window.length`).
        field: String,
        /// What is wrong, including the bad value.
        message: String,
    },
    /// The recorded data cannot determine the unknowns (rank deficiency, too few samples).
    #[error("{0}")]
    Data(String),
    /// The equations have no solution of the requested kind (TLS without a solution,
    /// singular T).
    #[error("{0}")]
    NoSolution(String),
    /// A numerical routine failed or refused non-finite values.
    #[error("{0}")]
    Numerical(String),
    /// The requested feature is not supported for this input.
    #[error("{0}")]
    NotSupported(String),
    /// A broken internal invariant: please report it.
    #[error("internal error (please report): {0}")]
    Internal(String),
}

impl Error {
    /// Builds an [`Error::Invalid`] for `field`.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Invalid { field: field.into(), message: message.into() }
    }

    /// Prefixes the field path of an [`Error::Invalid`] (`sub1` + `poles` → `sub1.poles`).
    pub fn in_field(self, prefix: &str) -> Self {
        match self {
            Error::Invalid { field, message } if !prefix.is_empty() => Error::Invalid {
                field: if field.is_empty() { prefix.to_string() } else { format!("{prefix}.{field}") },
                message,
            },
            other => other,
        }
    }
}
