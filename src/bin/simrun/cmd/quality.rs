//! `simrun quality FILE|-`: force closure, ε and volume of a contacts JSON.

use anyhow::{anyhow, Context, Result};
use grasplab::mechanics::json::{parse_quality_request, quality_json};
use grasplab::mechanics::{evaluate, QualityOptions, WrenchSpace};
use std::io::Read;
use std::path::Path;

/// Reads `file` (or standard input for `-`) as UTF-8; returns its display name and text.
fn read_input(file: &Path) -> Result<(String, String)> {
    if file.as_os_str() == "-" {
        let mut s = String::new();
        std::io::stdin()
            .read_to_string(&mut s)
            .context("<stdin>: cannot read")?;
        return Ok(("<stdin>".into(), s));
    }
    let name = file.display().to_string();
    let bytes = std::fs::read(file).with_context(|| format!("{name}: cannot read"))?;
    let s = String::from_utf8(bytes).map_err(|e| {
        anyhow!(
            "{name}: not UTF-8 text (byte {})",
            e.utf8_error().valid_up_to()
        )
    })?;
    Ok((name, s))
}

/// Prints the quality JSON of the request in `file`.
pub fn run(file: &Path, no_volume: bool, pretty: bool) -> Result<u8> {
    let (name, text) = read_input(file)?;
    let req = parse_quality_request(&text).map_err(|e| anyhow!("{name}: {e}"))?;
    for k in &req.unknown_keys {
        eprintln!("simrun: warning: {name}: unknown key {k:?} ignored");
    }
    let ws = WrenchSpace::new(&req.contacts, req.spec, req.center, req.torque_scale, None)
        .map_err(|(i, e)| anyhow!("{name}: contacts[{i}]: {e}"))?;
    let opts = QualityOptions {
        volume: req.volume && !no_volume,
        ..Default::default()
    };
    let q = evaluate(&ws, opts).map_err(|e| anyhow!("{name}: {e}"))?;
    if !q.closure.converged {
        eprintln!(
            "simrun: warning: {name}: ray shooting stopped at its iteration cap: force closure is not claimed"
        );
    }
    let v = quality_json(&req, &q);
    let out = if pretty {
        serde_json::to_string_pretty(&v)?
    } else {
        serde_json::to_string(&v)?
    };
    println!("{out}");
    Ok(0)
}
