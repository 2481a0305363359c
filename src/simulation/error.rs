//! Errors of the simulation layer (sweeps, SLURM submission, prune): each message names
//! the file, run or option and what was being done, and quotes the underlying cause, so
//! printing an error once (`{}`) says everything. Library callers can match on the
//! variant; the errors of one run directory stay [`RunError`], of one deck [`DeckError`].

use super::deck::DeckError;
use super::params::ParamError;
use super::runner::RunError;
use std::io;
use std::path::PathBuf;

/// Result with [`SimulationError`].
pub type Result<T> = std::result::Result<T, SimulationError>;

/// What went wrong in a sweep, a submission or a prune.
#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    /// An invalid grid, option, answer or run state, or a tool that failed; said in full.
    #[error("{0}")]
    Invalid(String),
    /// An I/O error (reading, writing, locking, starting a program) while doing `what`.
    #[error("{what}: {source}")]
    Io {
        /// What was being done, with the file or program.
        what: String,
        /// The underlying error.
        source: io::Error,
    },
    /// A JSON file that does not parse, or a record that cannot be encoded.
    #[error("{what}: {source}")]
    Json {
        /// What was being done, with the file.
        what: String,
        /// The underlying error.
        source: serde_json::Error,
    },
    /// Run parameters without a valid step plan.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A run of a sweep grid with invalid parameters.
    #[error("{run}: {source}")]
    GridRun {
        /// The run: its N, rate and realization.
        run: String,
        /// What is wrong with its parameters.
        source: ParamError,
    },
    /// A sweep run directory already holds a run with another deck.
    #[error(transparent)]
    Deck(#[from] DeckError),
    /// Writing the deck of a sweep run failed.
    #[error("writing the deck of {}: {source}", dir.display())]
    DeckWrite {
        /// The run directory.
        dir: PathBuf,
        /// Why.
        source: DeckError,
    },
    /// Running or reading a run directory failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// Reading dumps, partial results or a DUMPS_DELETED record, or writing one, failed.
    #[error(transparent)]
    Analysis(#[from] crate::error::Error),
}

/// Adds what was being done to an I/O or JSON error, the text made only on failure.
pub(crate) trait Doing<T> {
    fn doing(self, what: impl FnOnce() -> String) -> Result<T>;
}

impl<T> Doing<T> for std::result::Result<T, io::Error> {
    fn doing(self, what: impl FnOnce() -> String) -> Result<T> {
        self.map_err(|source| SimulationError::Io {
            what: what(),
            source,
        })
    }
}

impl<T> Doing<T> for std::result::Result<T, serde_json::Error> {
    fn doing(self, what: impl FnOnce() -> String) -> Result<T> {
        self.map_err(|source| SimulationError::Json {
            what: what(),
            source,
        })
    }
}
