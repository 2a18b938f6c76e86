//! `simrun`: the grasplab command line. A thin shell over the library: every
//! subcommand is a library call. Exit codes: 0 success, 1 a negative result
//! where a subcommand defines one, 2 bad input or an environment error.

use clap::{Parser, Subcommand};
use grasplab::cli;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "simrun",
    version,
    about = "grasplab: grasp mechanics, synthesis and simulation"
)]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Force closure, largest-ball quality ε and volume of a grasp given as contacts JSON.
    ///
    /// Reads FILE (or standard input for `-`) in the contacts schema documented in
    /// README.md and prints one JSON object on standard output.
    Quality {
        /// Contacts JSON file, or `-` for standard input.
        file: PathBuf,
        /// Skip the full-hull volume (ε and force closure need no hull).
        #[arg(long)]
        no_volume: bool,
        /// Pretty-print the JSON.
        #[arg(long)]
        pretty: bool,
    },
    /// Summary of a triangle mesh (STL, binary or ASCII): counts, bounding box,
    /// closedness, degenerate triangles.
    Mesh {
        /// Mesh file.
        file: PathBuf,
        /// Print JSON `{"triangles","vertices","bbox":{"min","max"},"closed","degenerate"}`.
        #[arg(long)]
        json: bool,
    },
    /// Writes the generated thesis objects that exist so far (sphere.stl, block.stl) into DIR.
    GenerateObjects {
        /// Output folder (created if missing).
        #[arg(default_value = "objects")]
        dir: PathBuf,
    },
}

fn main() -> ExitCode {
    let args = Args::parse();
    let res = match args.command {
        Command::Quality {
            file,
            no_volume,
            pretty,
        } => cli::quality(&file, no_volume, pretty),
        Command::Mesh { file, json } => cli::mesh(&file, json),
        Command::GenerateObjects { dir } => cli::generate_objects(&dir),
    };
    match res {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("simrun: error: {e}");
            ExitCode::from(2)
        }
    }
}
