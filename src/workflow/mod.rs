//! The workflow language: text → tokens → syntax tree with spans → validated,
//! resolved configuration. See `docs/workflow-language.md`.

pub mod ast;
pub mod diagnostics;
pub mod expr;
pub mod lexer;
pub mod overrides;
pub mod parser;
pub mod source;
pub mod units;
pub mod validate;

use crate::config::Config;
use diagnostics::{Diagnostic, Diagnostics};
use source::{Source, SourceMap, Span};
use std::fmt;
use std::path::Path;

/// A workflow that validated: its resolved configuration and its source.
#[derive(Clone, Debug)]
pub struct Workflow {
    pub config: Config,
    /// The workflow text as read.
    pub source: String,
    /// Overrides applied on top of it, as given.
    pub overrides: Vec<String>,
}

#[derive(Debug)]
pub enum LoadError {
    /// The file could not be read.
    Io { path: String, cause: std::io::Error },
    /// The workflow is invalid; `report` holds the rendered diagnostics.
    Invalid { report: String, count: usize },
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadError::Io { path, cause } => write!(f, "cannot read workflow {path}: {cause}"),
            LoadError::Invalid { report, .. } => f.write_str(report.trim_end()),
        }
    }
}

impl std::error::Error for LoadError {}

/// How far validation goes beyond the language.
#[derive(Clone, Debug)]
pub struct LoadOptions {
    /// Accept a scene whose estimated memory exceeds `memory` (`run --force`).
    pub allow_oversize: bool,
    /// Bytes the run may use; `None` checks no memory.
    pub memory: Option<u64>,
}

impl Default for LoadOptions {
    /// Refuse what cannot fit this machine's memory.
    fn default() -> Self {
        LoadOptions {
            allow_oversize: false,
            memory: crate::config::memory::machine(),
        }
    }
}

/// Reads, parses and validates a workflow file with `--set` overrides.
pub fn load_file(path: &Path, overrides: &[String]) -> Result<Workflow, LoadError> {
    load_file_with(path, overrides, &LoadOptions::default())
}

/// As [`load_file`], with explicit [`LoadOptions`].
pub fn load_file_with(path: &Path, overrides: &[String], options: &LoadOptions) -> Result<Workflow, LoadError> {
    let bytes = std::fs::read(path).map_err(|cause| LoadError::Io {
        path: path.display().to_string(),
        cause,
    })?;
    load_bytes_with(&path.display().to_string(), &bytes, overrides, options)
}

/// As [`load_file`], from bytes already read; `name` is used in messages.
pub fn load_bytes(name: &str, bytes: &[u8], overrides: &[String]) -> Result<Workflow, LoadError> {
    load_bytes_with(name, bytes, overrides, &LoadOptions::default())
}

/// As [`load_bytes`], with explicit [`LoadOptions`].
pub fn load_bytes_with(
    name: &str,
    bytes: &[u8],
    overrides: &[String],
    options: &LoadOptions,
) -> Result<Workflow, LoadError> {
    let mut sources = SourceMap::default();
    let mut diags = Diagnostics::default();
    let text = match std::str::from_utf8(bytes) {
        Ok(t) => t.to_string(),
        Err(e) => {
            // Show the text up to the bad byte; nothing after it can be trusted.
            let valid = e.valid_up_to();
            let text = String::from_utf8_lossy(&bytes[..valid]).into_owned();
            let id = sources.add(Source::new(name, text));
            diags.push(
                Diagnostic::error(
                    Span::new(id, valid, valid),
                    format!("the file is not UTF-8 text (invalid byte 0x{:02X})", bytes[valid]),
                )
                .with_hint("workflows are plain text files; is this the right file?"),
            );
            return Err(invalid(&diags, &sources));
        }
    };
    let id = sources.add(Source::new(name, text.clone()));
    let tokens = lexer::lex(&text, id, &mut diags);
    let mut doc = parser::parse(&tokens, id, text.len(), &mut diags);
    for o in overrides {
        overrides::apply(&mut doc, o, &mut sources, &mut diags);
    }
    if !diags.is_empty() {
        return Err(invalid(&diags, &sources));
    }
    match validate::resolve(&doc, Span::new(id, 0, text.len()), options, &mut diags) {
        Some(config) if diags.is_empty() => Ok(Workflow {
            config,
            source: text,
            overrides: overrides.to_vec(),
        }),
        Some(_) => Err(invalid(&diags, &sources)),
        None => {
            // Every failure should have reported its cause; never answer
            // with an empty report.
            if diags.is_empty() {
                diags.push(Diagnostic::error(
                    Span::new(id, 0, 0),
                    "the workflow could not be resolved, for a reason no check named",
                ));
            }
            Err(invalid(&diags, &sources))
        }
    }
}

fn invalid(diags: &Diagnostics, sources: &SourceMap) -> LoadError {
    LoadError::Invalid {
        report: diags.render(sources),
        count: diags.len(),
    }
}
