//! `milank`: the command-line face of the milank library ([`milank_cli::app`] holds the
//! commands).
//!
//! Exit status: 0 success; 2 bad input (case file, arguments); 3 physics or integration
//! failure; 4 I/O failure; 5 a run stopped early (partial output kept); 6 a comparison
//! outside its tolerance (`compare`; its report is written). Errors are one paragraph on
//! standard error.

use std::process::ExitCode;

use clap::Parser;

#[derive(Parser)]
#[command(name = "milank", version, about = "Exo-Milankovitch cycles: secular and N-body orbits driving one obliquity solver", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: milank_cli::app::Command,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    milank_cli::signals::install_cleanup();
    match cli.command.execute() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("milank: error: {e}");
            ExitCode::from(e.kind().exit_code())
        }
    }
}
