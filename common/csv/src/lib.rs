//! swellcast's CSV formats.
//!
//! - angle series in (`t,<channel>[,<channel>…]`): [`SeriesReader`], streaming, with the
//!   validation every consumer needs (header, numeric fields, increasing time, uniform
//!   sampling) and errors that name the file and line;
//! - series, truth and prediction files out: [`SeriesWriter`], [`TruthWriter`],
//!   [`PredictionWriter`], atomic (temporary file + rename).

mod reader;
mod writer;

pub use reader::{is_circular, LenientRow, SeriesReader, INTERVAL_TOLERANCE};
pub use writer::{
    Num, PredictionRow, PredictionWriter, SeriesWriter, TruthWriter, PREDICTION_HEADER,
    TRUTH_HEADER,
};

use std::fmt;
use std::path::{Path, PathBuf};

/// A problem with an input file, located by file and (1-based) line.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    pub path: PathBuf,
    pub line: Option<u64>,
    pub message: String,
}

impl InputError {
    pub fn new(path: &Path, line: Option<u64>, message: impl Into<String>) -> Self {
        InputError {
            path: path.to_path_buf(),
            line,
            message: message.into(),
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{}: {}", self.path.display(), l, self.message),
            None => write!(f, "{}: {}", self.path.display(), self.message),
        }
    }
}

impl std::error::Error for InputError {}
