//! `simrun quality FILE|-`: force closure, ε and volume of a contacts JSON.

use anyhow::{anyhow, Context, Result};
use grasplab::mechanics::json::{evaluate_request, parse_quality_request};
use std::io::Read;
use std::path::Path;
use std::path::PathBuf;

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

/// The quality JSON of one request (`name` for messages; warnings to
/// standard error).
fn one(name: &str, text: &str, no_volume: bool) -> Result<serde_json::Value> {
    let req = parse_quality_request(text).map_err(|e| anyhow!("{name}: {e}"))?;
    for k in &req.unknown_keys {
        eprintln!("simrun: warning: {name}: unknown key {k:?} ignored");
    }
    let (v, converged) = evaluate_request(&req, !no_volume).map_err(|e| anyhow!("{name}: {e}"))?;
    if !converged {
        eprintln!(
            "simrun: warning: {name}: ray shooting stopped at its iteration cap: force closure is not claimed"
        );
    }
    Ok(v)
}

/// `--jsonl`: one request per line, one result per line in input order
/// (blank lines skipped), computed on `threads` threads; a bad line gives
/// `{"line": N, "error": "..."}` and the rest go on.
pub fn run_jsonl(file: &Path, no_volume: bool, threads: usize) -> Result<u8> {
    use std::io::Write;
    let (name, text) = read_input(file)?;
    let lines: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .collect();
    let results = grasplab::util::par_map(lines.len(), threads, |k| {
        let (ln, l) = lines[k];
        let place = format!("{name}: line {}", ln + 1);
        let v = match one(&place, l, no_volume) {
            Ok(mut v) => {
                v["line"] = serde_json::json!(ln + 1);
                v
            }
            Err(e) => serde_json::json!({"line": ln + 1, "error": e.to_string()}),
        };
        v.to_string()
    });
    let out = std::io::stdout();
    let mut w = std::io::BufWriter::new(out.lock());
    for r in results {
        writeln!(w, "{r}")?;
    }
    w.flush()?;
    Ok(0)
}

/// Prints the quality JSON of the request in `file`; with `plot`, also
/// writes the wrench-space plot there (SVG).
pub fn run(file: &Path, no_volume: bool, pretty: bool, plot: Option<&Path>) -> Result<u8> {
    let (name, text) = read_input(file)?;
    let v = one(&name, &text, no_volume)?;
    if let Some(out) = plot {
        let req = parse_quality_request(&text).map_err(|e| anyhow!("{name}: {e}"))?;
        let ws = grasplab::mechanics::WrenchSpace::new(
            &req.contacts,
            req.spec,
            req.center,
            req.torque_scale,
            None,
        )
        .map_err(|(i, e)| anyhow!("{name}: contacts[{i}]: {e}"))?;
        let w: Vec<[f64; 6]> = ws
            .sets
            .iter()
            .flat_map(|s| s.wrenches.iter().copied())
            .collect();
        let svg = grasplab::render::plots::wrench_svg(
            &w,
            v["epsilon"].as_f64().unwrap_or(0.0),
            v["force_closure"].as_bool().unwrap_or(false),
            &super::grasp::cone_words(req.spec, None),
            (1000, 520),
        )?;
        grasplab::error::write_file(out, svg.as_bytes())?;
        eprintln!("simrun: wrote {}", out.display());
    }
    let out = if pretty {
        serde_json::to_string_pretty(&v)?
    } else {
        serde_json::to_string(&v)?
    };
    println!("{out}");
    Ok(0)
}

/// Force closure, largest-ball quality ε and volume of a grasp given as contacts JSON.
///
/// Reads FILE (or standard input for `-`) in the contacts schema documented in
/// docs/quality.md and prints one JSON object on standard output.
#[derive(clap::Args)]
pub struct Args {
    /// Contacts JSON file, or `-` for standard input.
    pub file: PathBuf,
    /// Skip the full-hull volume (ε and force closure need no hull).
    #[arg(long)]
    pub no_volume: bool,
    /// Pretty-print the JSON.
    #[arg(long)]
    pub pretty: bool,
    /// One request per line in, one result per line out, in order
    /// (a bad line gives an error record with its line number).
    #[arg(long)]
    pub jsonl: bool,
    /// Worker threads for --jsonl (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Also plot the wrench space (force and torque projections, the
    /// largest ball, ε in the title) to this SVG file.
    #[arg(long, value_name = "OUT.svg", conflicts_with = "jsonl")]
    pub plot: Option<PathBuf>,
}

/// `simrun quality`.
pub fn exec(a: Args) -> Result<u8> {
    if a.jsonl {
        run_jsonl(&a.file, a.no_volume, super::threads(a.threads)?)
    } else {
        run(&a.file, a.no_volume, a.pretty, a.plot.as_deref())
    }
}
