//! Library side of the `simrun` subcommands (the binary only parses arguments).

use crate::mechanics::json::{parse_quality_request, quality_json};
use crate::mechanics::{evaluate, QualityOptions, WrenchSpace};
use std::io::Read;
use std::path::Path;

/// An error for the command line: one line, naming the file and the place.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct CliError(pub String);

fn read_input(file: &Path) -> Result<(String, String), CliError> {
    if file.as_os_str() == "-" {
        let mut s = String::new();
        std::io::stdin()
            .read_to_string(&mut s)
            .map_err(|e| CliError(format!("<stdin>: cannot read: {e}")))?;
        Ok(("<stdin>".into(), s))
    } else {
        let name = file.display().to_string();
        let bytes =
            std::fs::read(file).map_err(|e| CliError(format!("{name}: cannot read: {e}")))?;
        let s = String::from_utf8(bytes).map_err(|e| {
            CliError(format!(
                "{name}: not UTF-8 text (byte {})",
                e.utf8_error().valid_up_to()
            ))
        })?;
        Ok((name, s))
    }
}

/// `simrun quality FILE|-`: prints the quality JSON; returns the exit code.
pub fn quality(file: &Path, no_volume: bool, pretty: bool) -> Result<u8, CliError> {
    let (name, text) = read_input(file)?;
    let req = parse_quality_request(&text).map_err(|e| CliError(format!("{name}: {e}")))?;
    for k in &req.unknown_keys {
        eprintln!("simrun: warning: {name}: unknown key {k:?} ignored");
    }
    let ws = WrenchSpace::new(&req.contacts, req.spec, req.center, req.torque_scale, None)
        .map_err(|(i, e)| CliError(format!("{name}: contacts[{i}]: {e}")))?;
    let opts = QualityOptions {
        volume: req.volume && !no_volume,
        ..Default::default()
    };
    let q = evaluate(&ws, opts).map_err(|e| CliError(format!("{name}: {e}")))?;
    let v = quality_json(&req, &q);
    let out = if pretty {
        serde_json::to_string_pretty(&v)
    } else {
        serde_json::to_string(&v)
    }
    .map_err(|e| CliError(format!("cannot encode result: {e}")))?;
    println!("{out}");
    Ok(0)
}
