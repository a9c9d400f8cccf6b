//! The command line: the top-level parser. Each subcommand's arguments are its request
//! struct in `commands/` (clap derive; the doc comments are the help text), parsed by
//! clap into typed, checked values (`--frames` into a [`crate::paint::FrameSelection`],
//! `--shard` into a [`crate::sweep::Shard`], ...), so a command receives no raw string.

use clap::Parser;

use crate::commands::Request;

/// Headless, deterministic simulator of multi-robot formation building with obstacle
/// avoidance (Savkin et al.). Exit codes: 0 success, 2 bad input, 1 runtime failure.
#[derive(Debug, Parser)]
#[command(name = "formation-sim", version, about)]
pub struct Cli {
    /// The subcommand and its arguments.
    #[command(subcommand)]
    pub command: Request,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_line_definition_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
