//! Output files: created up front (so an unwritable path fails before any work), removed again
//! if the command aborts, `-` meaning stdout.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

/// Where a command writes its result.
pub enum Output {
    /// Standard output.
    Stdout(io::Stdout),
    /// A file created by [`Output::create`].
    File {
        /// Its path.
        path: PathBuf,
        /// Buffered writer.
        writer: BufWriter<File>,
    },
}

impl Output {
    /// Creates (truncates) `path`, or selects stdout for `-`.
    ///
    /// # Errors
    /// The file cannot be created (missing directory, permissions, a directory of that name).
    pub fn create(path: &Path) -> Result<Self> {
        if path.as_os_str() == "-" {
            return Ok(Output::Stdout(io::stdout()));
        }
        let file = File::create(path)
            .with_context(|| format!("cannot create output file `{}`", path.display()))?;
        Ok(Output::File {
            path: path.to_path_buf(),
            writer: BufWriter::new(file),
        })
    }

    /// Writes everything.
    ///
    /// # Errors
    /// An IO error, naming the file.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        match self {
            Output::Stdout(s) => s.lock().write_all(bytes).context("cannot write to stdout"),
            Output::File { path, writer } => writer
                .write_all(bytes)
                .with_context(|| format!("cannot write `{}`", path.display())),
        }
    }

    /// Flushes.
    ///
    /// # Errors
    /// An IO error, naming the file.
    pub fn finish(&mut self) -> Result<()> {
        match self {
            Output::Stdout(s) => s.flush().context("cannot write to stdout"),
            Output::File { path, writer } => writer
                .flush()
                .with_context(|| format!("cannot write `{}`", path.display())),
        }
    }

    /// Removes the (incomplete) file after an error; nothing for stdout.
    pub fn abandon(&self) {
        if let Output::File { path, .. } = self {
            let _ = std::fs::remove_file(path);
        }
    }

    /// `stdout` or the file's path, for messages.
    pub fn describe(&self) -> String {
        match self {
            Output::Stdout(_) => "stdout".to_string(),
            Output::File { path, .. } => path.display().to_string(),
        }
    }
}
