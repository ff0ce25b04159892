//! SIGINT and SIGTERM: the process's temporary output directories are removed
//! ([`milank::io::remove_live_temporaries`]) and it exits with status 130. Batch schedulers
//! (Slurm) send SIGTERM at a job's time limit; a sweep writes in place and keeps its
//! finished points in its journal.

/// Installs the handler (once, at the start of the program).
pub fn install_cleanup() {
    let _ = ctrlc::set_handler(|| {
        if milank::io::remove_live_temporaries() > 0 {
            eprintln!("milank: interrupted; temporary output removed");
        } else {
            eprintln!("milank: interrupted");
        }
        std::process::exit(130);
    });
}
