//! The controller process: `asmc-controller [FORMATION OPTIONS] [--listen 127.0.0.1:0]`
//! (see `asmc_examples::link`).

use asmc_examples::link::{controller_program, ControllerArgs};
use asmc_examples::program::exit_code;
use clap::{CommandFactory, Parser};
use std::process::ExitCode;

fn main() -> ExitCode {
    let a = ControllerArgs::parse();
    exit_code(controller_program(&a), ControllerArgs::command)
}
