//! `simrun`: the grasplab command line. A thin shell over the library: every
//! subcommand is a library call, its flags (`#[derive(clap::Args)]`) and its
//! handler in its own module of `cmd/`; argument types (sizes, poses, joint
//! lists, backends) are parsed by clap value parsers in `args.rs`. Exit codes
//! are decided here only: 0 success, 1 a negative result where a subcommand
//! defines one, 2 bad input or an environment error (one line on standard
//! error naming the file and place).

mod args;
mod cmd;

use clap::{Parser, Subcommand};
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

// Parsed once per process: the size of the `plan` variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Command {
    Quality(cmd::quality::Args),
    Mesh(cmd::mesh::Args),
    GenerateObjects(cmd::generate::ObjectsArgs),
    GenerateHands(cmd::generate::HandsArgs),
    Grasp(cmd::grasp::Args),
    Experiments(cmd::grasp::ExperimentsArgs),
    GenerateScenes(cmd::generate::ScenesArgs),
    Diff(cmd::diff::Args),
    Golden(cmd::diff::GoldenArgs),
    Run(cmd::run::Args),
    Plan(cmd::plan::Args),
    Validate(cmd::validate::Args),
    Batch(cmd::batch::Args),
    #[command(external_subcommand)]
    External(Vec<String>),
    Hand(cmd::hand::Args),
}

/// Parses the arguments; a usage error is one line on standard error, exit 2.
fn parse(argv: Vec<String>) -> Result<Args, ExitCode> {
    Args::try_parse_from(argv).map_err(|e| {
        use clap::error::ErrorKind;
        if matches!(
            e.kind(),
            ErrorKind::DisplayHelp
                | ErrorKind::DisplayVersion
                | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
        ) {
            let _ = e.print();
            return ExitCode::from(
                if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    2
                } else {
                    0
                },
            );
        }
        let text = e.to_string();
        eprintln!(
            "simrun: {}",
            text.lines().next().unwrap_or("error: bad arguments")
        );
        ExitCode::from(2)
    })
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().collect();
    let mut args = match parse(argv) {
        Ok(a) => a,
        Err(code) => return code,
    };
    // `simrun SCENE.ron …` means `simrun run SCENE.ron …`.
    if let Command::External(v) = &args.command {
        if v.first().is_some_and(|s| s.ends_with(".ron")) {
            let mut argv = vec!["simrun".to_string(), "run".to_string()];
            argv.extend(v.iter().cloned());
            args = match parse(argv) {
                Ok(a) => a,
                Err(code) => return code,
            };
        } else {
            eprintln!(
                "simrun: error: unknown subcommand {:?} (see simrun --help)",
                v.first().cloned().unwrap_or_default()
            );
            return ExitCode::from(2);
        }
    }
    let res = match args.command {
        Command::Quality(a) => cmd::quality::exec(a),
        Command::Mesh(a) => cmd::mesh::exec(a),
        Command::GenerateObjects(a) => cmd::generate::exec_objects(a),
        Command::GenerateHands(a) => cmd::generate::exec_hands(a),
        Command::GenerateScenes(a) => cmd::generate::exec_scenes(a),
        Command::Grasp(a) => cmd::grasp::exec(a),
        Command::Experiments(a) => cmd::grasp::exec_experiments(a),
        Command::Diff(a) => cmd::diff::exec(a),
        Command::Golden(a) => cmd::diff::exec_golden(a),
        Command::Run(a) => cmd::run::exec(a),
        Command::Plan(a) => cmd::plan::exec(a),
        Command::Validate(a) => cmd::validate::exec(a),
        Command::Batch(a) => cmd::batch::exec(a),
        Command::Hand(a) => cmd::hand::exec(a),
        Command::External(_) => unreachable!("handled above"),
    };
    match res {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            // One line on standard error, whatever an error quoted from the input.
            let msg = grasplab::error::one_line(e.to_string());
            eprintln!("simrun: error: {msg}");
            ExitCode::from(2)
        }
    }
}
