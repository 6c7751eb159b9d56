//! `fibersweep`: the command-line front end. The physics lives in `fiber-core`; this is glue.

mod one;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "fibersweep", version, about = "Flexible fibers in shear flow (Skjetne, Ross & Klingenberg 1997)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one fiber and print its XZ-plane crossings and a summary.
    One(one::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::One(args) => one::run(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
