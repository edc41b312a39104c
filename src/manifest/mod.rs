//! Experiment manifests (TOML): file -> typed, validated experiment -> grid of runs with
//! canonical ids. Checked in two layers: `raw` mirrors the file and rejects unknown keys and
//! wrong types (every problem, with line and column), `resolve` turns it into runs in SI units
//! and applies the cross-field rules. Nothing is simulated until the whole grid validates. A
//! manifest's material is a file of parameter values (`material`), checked the same way.

pub mod id;
pub mod material;
pub mod raw;
pub mod resolve;
pub mod spec;

pub use spec::{Experiment, FrameField, FrameTime, Material, Protocol, Recording, RunSpec};
use std::fmt;
use std::path::{Path, PathBuf};

/// One problem in a manifest, located in its file.
#[derive(Clone, Debug, PartialEq)]
pub struct Diag {
    pub file: PathBuf,
    pub line: usize,
    pub col: usize,
    /// The key at fault (dotted path).
    pub key: String,
    pub message: String,
}

impl fmt::Display for Diag {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: `{}`: {}",
            self.file.display(),
            self.line,
            self.col,
            self.key,
            self.message
        )
    }
}

/// A value with the place in the file it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct At<T> {
    pub v: T,
    pub line: usize,
    pub col: usize,
}

impl<T> At<T> {
    /// Where the value stands in the file, without the value (what a diagnostic points at).
    pub fn place(&self) -> At<()> {
        At {
            v: (),
            line: self.line,
            col: self.col,
        }
    }
}

/// 1-based line and column of a byte offset.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// The largest manifest or material file read: 4 MiB, a thousand times the largest manifest of
/// experiments/ (a zip list of 100 000 values fits), so that no file (`/dev/zero`, a binary
/// named by mistake) can fill the memory before it is refused.
pub const MAX_FILE_BYTES: usize = 4 << 20;

/// The text of a manifest or material file, at most [`MAX_FILE_BYTES`] of UTF-8.
pub fn read_text(path: &Path) -> Result<String, String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() > MAX_FILE_BYTES {
        return Err(format!(
            "the file is larger than {MAX_FILE_BYTES} bytes (4 MiB), the limit of a manifest or \
             material file"
        ));
    }
    String::from_utf8(bytes)
        .map_err(|e| format!("not UTF-8 text (at byte {})", e.utf8_error().valid_up_to()))
}

/// Reads, checks and expands a manifest file.
pub fn load(path: &Path) -> Result<Experiment, Vec<Diag>> {
    let text = read_text(path).map_err(|e| {
        vec![Diag {
            file: path.to_path_buf(),
            line: 0,
            col: 0,
            key: String::new(),
            message: format!("cannot read the manifest: {e}"),
        }]
    })?;
    load_str(path, &text)
}

/// Checks and expands manifest text (`path` names it in messages).
pub fn load_str(path: &Path, text: &str) -> Result<Experiment, Vec<Diag>> {
    let (raw, mut diags) = raw::parse(path, text)?;
    match resolve::resolve(path, raw) {
        Ok(exp) if diags.is_empty() => Ok(exp),
        Ok(_) => Err(diags),
        Err(more) => {
            diags.extend(more);
            diags.sort_by_key(|d| (d.line, d.col));
            Err(diags)
        }
    }
}
