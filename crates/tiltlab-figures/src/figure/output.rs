//! [`Output`]: the files, notes, thesis comparisons and facts one generator produced, and the
//! writers that put its data files on disk in the one data format (CSV with shortest
//! round-trip numbers, pretty JSON).

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::check::Check;
use super::number::fmt_f64;
use crate::FigureError;

/// What a generator produced.
#[derive(Debug, Default)]
pub struct Output {
    /// Files written (absolute or relative to the working directory).
    pub files: Vec<PathBuf>,
    /// Free-text notes for the manifest (choices, discrepancies).
    pub notes: Vec<String>,
    /// Comparisons with the thesis.
    pub checks: Vec<Check>,
    /// Extra structured facts for the manifest.
    pub facts: serde_json::Map<String, Value>,
}

impl Output {
    fn write(&mut self, path: PathBuf, bytes: &[u8]) -> Result<PathBuf, FigureError> {
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|source| FigureError::Io {
                path: parent.to_path_buf(),
                source,
            })?;
        }
        std::fs::write(&path, bytes).map_err(|source| FigureError::Io {
            path: path.clone(),
            source,
        })?;
        self.files.push(path.clone());
        Ok(path)
    }

    /// Writes a CSV of numbers (`NaN` for missing values; shortest round-trip formatting).
    ///
    /// # Errors
    /// [`FigureError::Io`].
    pub fn csv(
        &mut self,
        dir: &Path,
        name: &str,
        header: &[&str],
        rows: &[Vec<f64>],
    ) -> Result<PathBuf, FigureError> {
        let mut s = header.join(",");
        s.push('\n');
        for r in rows {
            let cells: Vec<String> = r.iter().map(|v| fmt_f64(*v)).collect();
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        self.write(dir.join(name), s.as_bytes())
    }

    /// Writes a CSV of preformatted cells.
    ///
    /// # Errors
    /// [`FigureError::Io`].
    pub fn csv_cells(
        &mut self,
        dir: &Path,
        name: &str,
        header: &[&str],
        rows: &[Vec<String>],
    ) -> Result<PathBuf, FigureError> {
        let mut s = header.join(",");
        s.push('\n');
        for r in rows {
            let cells: Vec<String> = r
                .iter()
                .map(|c| {
                    if c.contains(',') || c.contains('"') {
                        format!("\"{}\"", c.replace('"', "\"\""))
                    } else {
                        c.clone()
                    }
                })
                .collect();
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        self.write(dir.join(name), s.as_bytes())
    }

    /// Writes pretty JSON.
    ///
    /// # Errors
    /// [`FigureError::Io`].
    pub fn json(&mut self, dir: &Path, name: &str, value: &Value) -> Result<PathBuf, FigureError> {
        let s = serde_json::to_string_pretty(value).unwrap_or_else(|_| "null".into());
        self.write(dir.join(name), s.as_bytes())
    }

    /// Writes a text file (e.g. an OBJ mesh).
    ///
    /// # Errors
    /// [`FigureError::Io`].
    pub fn text(&mut self, dir: &Path, name: &str, content: &str) -> Result<PathBuf, FigureError> {
        self.write(dir.join(name), content.as_bytes())
    }

    /// Records the files of a picture written by a `tiltlab_plot` drawing function.
    ///
    /// # Errors
    /// The plot's error.
    pub fn picture(
        &mut self,
        written: Result<Vec<PathBuf>, tiltlab_plot::PlotError>,
    ) -> Result<(), FigureError> {
        self.files.extend(written?);
        Ok(())
    }

    /// Adds a note.
    pub fn note(&mut self, s: impl Into<String>) {
        self.notes.push(s.into());
    }

    /// Adds a comparison with the thesis (built by one of [`Check`]'s constructors).
    pub fn check(&mut self, check: Check) {
        self.checks.push(check);
    }
}
