//! The verbs of `harness`, one module each. `main` parses the flags and calls [`dispatch`]; a
//! verb returns `Ok` or an [`Error`], and the error becomes the exit status in one place
//! ([`Error::exit_code`]): 2 for bad input (nothing simulated or written), 1 for a run that did
//! not end done or a failure of the machine.

mod bench;
mod expand;
mod export;
mod query;
mod reference;
mod report;
mod run;
mod simulate;
mod status;
mod submit;

use crate::cli::Verb;
use crate::manifest::{self, Diag, Experiment};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why a verb did not succeed.
#[derive(Debug)]
pub enum Error {
    /// Bad flags or a bad file: each message on a line of its own; exit status 2.
    BadInput(Vec<String>),
    /// The problems of a manifest, all of them: exit status 2, nothing simulated.
    BadManifest(PathBuf, Vec<Diag>),
    /// The machine or the cluster refused (a write, a scheduler call): exit status 1.
    Failed(String),
    /// Runs ended but not every one ended done (they are recorded with their reasons): exit
    /// status 1, nothing more to say.
    NotDone,
}

impl Error {
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::BadInput(_) | Error::BadManifest(..) => 2,
            Error::Failed(_) | Error::NotDone => 1,
        }
    }

    /// Prints the error on stderr.
    pub fn report(&self) {
        match self {
            Error::BadInput(errs) => errs.iter().for_each(|e| eprintln!("error: {e}")),
            Error::BadManifest(path, diags) => {
                let n = diags.len();
                for d in diags {
                    eprintln!("error: {d}");
                }
                eprintln!(
                    "{n} problem{} in {}; nothing was simulated",
                    if n == 1 { "" } else { "s" },
                    path.display()
                );
            }
            Error::Failed(msg) => eprintln!("error: {msg}"),
            Error::NotDone => {}
        }
    }

    pub fn bad(msg: impl Into<String>) -> Error {
        Error::BadInput(vec![msg.into()])
    }
}

impl From<crate::slurm::Error> for Error {
    fn from(e: crate::slurm::Error) -> Error {
        match e {
            crate::slurm::Error::BadInput(errs) => Error::BadInput(errs),
            crate::slurm::Error::Failed(msg) => Error::Failed(msg),
        }
    }
}

/// Runs one verb.
pub fn dispatch(verb: Verb) -> Result<(), Error> {
    match verb {
        Verb::Expand(a) => expand::expand(a),
        Verb::Run(a) => run::run(a),
        Verb::Status(a) => status::status(a),
        Verb::Simulate(a) => simulate::simulate(a),
        Verb::Query(a) => query::query(a),
        Verb::Export(a) => export::export(a),
        Verb::Report(a) => report::report(a),
        Verb::Submit(a) => submit::submit(a),
        Verb::SlurmTask(a) => submit::slurm_task(a),
        Verb::Bench(a) => bench::bench(a),
        Verb::Params(a) => reference::params(a),
        Verb::Schema => reference::schema(),
    }
}

/// Writes to stdout; a closed pipe (`| head`) is not an error worth a panic.
fn emit(text: &str) {
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|_| out.flush());
}

/// Reads, checks and expands a manifest.
fn load(path: &Path) -> Result<Experiment, Error> {
    manifest::load(path).map_err(|diags| Error::BadManifest(path.to_path_buf(), diags))
}
