//! The Table 1 reproduction: `cargo run --release --example table1 -- [OPTIONS]`
//! (`--help` lists them; the same program is `asmc table1`).

use asmc_examples::cli::Table1Args;
use asmc_examples::program::{exit_code, table1};
use clap::{CommandFactory, Parser};
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = Table1Args::parse();
    exit_code(table1(&args), Table1Args::command)
}
