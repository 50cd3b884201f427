fn main() {
    // Rust ignores SIGPIPE, so a `println!` into a closed pipe (`perigrain check … | head`)
    // panics with a backtrace; a command-line tool should end quietly instead, as `cat` does.
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any thread starts; it only restores the
    // default disposition of one signal.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    std::process::exit(perigrain::cli::main());
}
