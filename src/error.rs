//! The bottom floor's errors: refused input ([`LoadError`]: file, place,
//! message), a refused setting ([`FieldError`]: field, message) and an I/O
//! error with its path ([`IoError`]); the one RON reader that produces
//! `LoadError`s with line and column ([`parse_ron`], [`read_ron`]), and the
//! atomic writers. Errors that join several floors live where they meet
//! ([`crate::scene::Error`] for scenes, experiments and golden frames). Hand files, grasp scenes and task scenes all read through
//! here, so every message has the form `FILE: PLACE: MESSAGE`.

use serde::de::DeserializeOwned;
use std::path::Path;

/// Input that was refused: the file, where in it (`"line 3, column 7"`,
/// `"bodies[2] \"block\""`, `"fingers[1].joints[0]"`; may be empty) and what
/// is wrong. Displayed as `FILE: PLACE: MESSAGE` (`FILE: MESSAGE` without a place).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}: {}{message}", if place.is_empty() { String::new() } else { format!("{place}: ") })]
pub struct LoadError {
    /// The file (as given, or `<stdin>`).
    pub file: String,
    /// Where in the file; empty when the whole file is meant.
    pub place: String,
    /// What is wrong.
    pub message: String,
}

impl LoadError {
    /// An error at `place` of `file`.
    pub fn new(
        file: impl Into<String>,
        place: impl Into<String>,
        message: impl std::fmt::Display,
    ) -> Self {
        LoadError {
            file: file.into(),
            place: one_line(place.into()),
            message: one_line(message.to_string()),
        }
    }

    /// An error about the whole file (no place).
    pub fn file(file: impl Into<String>, message: impl std::fmt::Display) -> Self {
        Self::new(file, "", message)
    }
}

/// A setting that was refused: which field (a dotted path such as
/// `"settings.rolls"` or `"contact.mu"`) and why. Checks of settings structs
/// return it; a loader turns it into a [`LoadError`] naming its file
/// ([`FieldError::in_file`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct FieldError {
    /// The field (dotted path).
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl FieldError {
    /// `field` refused because of `message`.
    pub fn new(field: impl Into<String>, message: impl std::fmt::Display) -> Self {
        FieldError {
            field: field.into(),
            message: message.to_string(),
        }
    }

    /// The same error with `prefix.` put before the field.
    pub fn under(self, prefix: &str) -> Self {
        FieldError {
            field: format!("{prefix}.{}", self.field),
            message: self.message,
        }
    }

    /// The error as refused input of `file`, its place the field.
    pub fn in_file(self, file: &str) -> LoadError {
        LoadError::new(file, self.field, self.message)
    }
}

/// `text` on one line: carriage returns dropped, line breaks shown as `⏎`
/// (parsers below sometimes quote several lines of the input).
pub fn one_line(text: String) -> String {
    text.replace('\r', "").replace('\n', "⏎")
}

/// Parses RON text (with the `implicit_some` extension) into `T`; a syntax or
/// schema error names `file` and the line and column.
pub fn parse_ron<T: DeserializeOwned>(file: &str, text: &str) -> Result<T, LoadError> {
    let opts =
        ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    opts.from_str(text).map_err(|e| {
        LoadError::new(
            file,
            format!("line {}, column {}", e.span.start.line, e.span.start.col),
            e.code,
        )
    })
}

/// Reads a file as UTF-8 text; the error names the file.
pub fn read_text(path: &Path) -> Result<String, LoadError> {
    std::fs::read_to_string(path)
        .map_err(|e| LoadError::file(path.display().to_string(), format!("cannot read: {e}")))
}

/// Reads and parses a RON file (see [`parse_ron`]).
pub fn read_ron<T: DeserializeOwned>(path: &Path) -> Result<T, LoadError> {
    parse_ron(&path.display().to_string(), &read_text(path)?)
}

/// A file or folder that could not be read or written, with its path.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {source}")]
pub struct IoError {
    /// The file or folder.
    pub path: String,
    /// Why.
    pub source: std::io::Error,
}

impl IoError {
    /// An I/O error on `path`.
    pub fn new(path: &Path, source: std::io::Error) -> Self {
        IoError {
            path: path.display().to_string(),
            source,
        }
    }
}

/// Creates folder `dir` (and its parents); the error names it.
pub fn create_dir(dir: &Path) -> Result<(), IoError> {
    std::fs::create_dir_all(dir).map_err(|e| IoError::new(dir, e))
}

/// Writes `bytes` to `path` atomically ([`crate::util::write_atomic`]); the error names it.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    crate::util::write_atomic(path, bytes).map_err(|e| IoError::new(path, e))
}

/// [`write_file`] after creating `path`'s folder (and its parents) when
/// missing; either error names its path.
pub fn write_file_in_new_dir(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    create_parent(path)?;
    write_file(path, bytes)
}

/// Creates the folder `path` will be written in (nothing for a bare name).
pub fn create_parent(path: &Path) -> Result<(), IoError> {
    match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(dir) => create_dir(dir),
        None => Ok(()),
    }
}

/// Writes `value` as pretty JSON plus a newline to `path`, atomically.
pub fn write_json<T: serde::Serialize + ?Sized>(path: &Path, value: &T) -> Result<(), IoError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| IoError::new(path, e.into()))?;
    write_file(path, format!("{text}\n").as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_file_and_place() {
        assert_eq!(
            LoadError::new("a.ron", "world", "bad").to_string(),
            "a.ron: world: bad"
        );
        assert_eq!(LoadError::file("a.ron", "bad").to_string(), "a.ron: bad");
        let e: LoadError = parse_ron::<(u32, u32)>("s.ron", "(1,\n x)").unwrap_err();
        assert!(
            e.to_string().starts_with("s.ron: line 2, column 2: "),
            "{e}"
        );
    }
}
