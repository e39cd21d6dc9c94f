//! The `hysfit` command line: a thin layer over the library (see `src/cli/`).

// `!(x > 0.0)` rejects NaN as well, as in the library.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod cli;

fn main() -> std::process::ExitCode {
    #[cfg(unix)]
    {
        // `hysfit … | head` should end quietly, as other Unix tools do
        unsafe {
            libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        }
        // Ctrl-C or a kill: remove the temporary files of unfinished outputs
        // (their targets stay as they were), then exit 128 + the signal
        use signal_hook::consts::{SIGINT, SIGTERM};
        if let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) {
            std::thread::spawn(move || {
                if let Some(sig) = signals.forever().next() {
                    hysfit::io::remove_live_temps();
                    std::process::exit(128 + sig);
                }
            });
        }
    }
    cli::run()
}
