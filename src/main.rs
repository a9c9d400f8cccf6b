//! Thin entry point: parse the command line, run, print the error once, exit 0/1/2.

#![allow(clippy::print_stderr, reason = "the one place that prints the error")]

use clap::Parser;

fn main() {
    // Mesa's Vulkan loader complains on stderr ("XDG_RUNTIME_DIR is invalid or not set")
    // on headless machines without a login session; it only wants a directory to probe
    // for a display server we never use. Set before any thread starts.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    let cli = match formation_sim::cli::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // Help and version go to stdout with exit 0; usage errors exit 2.
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            std::process::exit(code);
        }
    };
    if let Err(e) = formation_sim::interrupt::install() {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
    let lanes = std::env::var("FORMATION_SIM_LANES").ok();
    if let Err(e) = formation_sim::commands::run(cli.command.into_request(lanes)) {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
