//! Thin entry point: parse the command line and the environment, run, print the error
//! once, exit 0/1/2.

#![allow(clippy::print_stderr, reason = "the one place that prints the error")]

use clap::Parser;

use formation_sim::environment::Environment;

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
    let run = || -> formation_sim::error::Result<()> {
        let env = Environment::from_env()?;
        formation_sim::interrupt::install()?;
        formation_sim::commands::run(cli.command, &env)
    };
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
