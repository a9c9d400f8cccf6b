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
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    tune_malloc_for_render();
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

/// glibc's malloc settings for `render`: thresholds high enough that freed blocks of up
/// to 64 MiB stay in the heap for reuse instead of going back to the kernel.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const RENDER_TUNABLES: &str =
    "glibc.malloc.mmap_threshold=67108864:glibc.malloc.trim_threshold=1073741824";

/// Mesa's software rasterisers allocate and free tens of megabytes of scene memory each
/// frame of a swarm through glibc's malloc. By default glibc hands blocks that large to
/// the kernel (mmap) and takes them back (munmap), so every frame faults its memory in
/// afresh: 1.6 M page faults and a sixth of the CPU in the kernel for 301 frames of
/// swarm_10k (README, "Performance"). glibc reads its tunables only when a process
/// starts, so `render` starts itself again, once, with [`RENDER_TUNABLES`], before any
/// thread exists; the same program with the same arguments, so nothing else changes.
/// A `GLIBC_TUNABLES` already set (even empty) is left as it is; if the restart fails,
/// the run goes on untuned.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn tune_malloc_for_render() {
    use std::os::unix::process::CommandExt;
    if std::env::var_os("GLIBC_TUNABLES").is_some()
        || std::env::args_os().nth(1).is_none_or(|a| a != "render")
    {
        return;
    }
    let Ok(exe) = std::env::current_exe() else {
        return;
    };
    let mut args = std::env::args_os();
    let mut again = std::process::Command::new(exe);
    if let Some(arg0) = args.next() {
        again.arg0(arg0);
    }
    // `exec` returns only if it failed; then this process simply carries on.
    let _failed = again
        .args(args)
        .env("GLIBC_TUNABLES", RENDER_TUNABLES)
        .exec();
}
