//! The plant process: `asmc-plant --controller ADDR [FORMATION OPTIONS]` (see
//! `asmc_examples::link`).

use asmc_examples::link::{plant_program, PlantArgs};
use asmc_examples::program::exit_code;
use clap::{CommandFactory, Parser};
use std::process::ExitCode;

fn main() -> ExitCode {
    let a = PlantArgs::parse();
    exit_code(plant_program(&a), PlantArgs::command)
}
