//! The programs in one binary: `asmc run [OPTIONS]` (one formation run, the `formation`
//! example), `asmc table1 [OPTIONS]` (the Table 1 reproduction), `asmc ibvs [OPTIONS]` (one
//! visual-servoing run), `asmc tune [OPTIONS]` (gain tuning) and `asmc landing [OPTIONS]`
//! (PLASMC landing a quadrotor); `asmc help` lists them.

use asmc_examples::cli::{AsmcCli, AsmcCommand};
use asmc_examples::program::{exit_code, formation, ibvs, table1};
use asmc_examples::tune::tune;
use clap::{CommandFactory, Parser};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = AsmcCli::parse();
    let (name, result) = match &cli.command {
        AsmcCommand::Run(a) => ("run", formation(a)),
        AsmcCommand::Table1(a) => ("table1", table1(a)),
        AsmcCommand::Ibvs(a) => ("ibvs", ibvs(a)),
        AsmcCommand::Tune(a) => ("tune", tune(a)),
        AsmcCommand::Landing(a) => ("landing", asmc_examples::landing::landing_program(a)),
    };
    exit_code(result, || {
        AsmcCli::command()
            .find_subcommand(name)
            .expect("every subcommand is declared")
            .clone()
            .bin_name(format!("asmc {name}"))
    })
}
