//! One formation run (Sec. V): `cargo run --release --example formation -- [OPTIONS]`
//! (`--help` lists them; the same program is `asmc run`).

use asmc_examples::cli::FormationArgs;
use asmc_examples::program::{exit_code, formation};
use clap::{CommandFactory, Parser};
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = FormationArgs::parse();
    exit_code(formation(&args), FormationArgs::command)
}
