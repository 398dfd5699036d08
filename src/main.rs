//! The `synapse` binary: a thin shell over the library's command-line front end.

fn main() {
    restore_default_sigpipe();
    // Scenes come one after another in the REPL and in perception; reuse their memory.
    synapse::memory::set_freed_memory(synapse::memory::FreedMemory::KeepForReuse);
    let code = std::thread::Builder::new()
        .name("synapse".into())
        .stack_size(synapse::cli::STACK_BYTES)
        .spawn(synapse::cli::main)
        .map(|worker| worker.join().unwrap_or(101))
        // No thread (the system refused the stack): run here, with the default stack.
        .unwrap_or_else(|_| synapse::cli::main());
    std::process::exit(code);
}

/// Rust ignores SIGPIPE, so `synapse explain … | head` would end in a panic when `head`
/// closes the pipe; like other command-line tools, stop quietly instead.
#[cfg(unix)]
fn restore_default_sigpipe() {
    extern "C" {
        fn signal(signum: i32, handler: usize) -> usize;
    }
    const SIGPIPE: i32 = 13;
    const SIG_DFL: usize = 0;
    // SAFETY: installing the default disposition for SIGPIPE before any thread starts.
    unsafe {
        signal(SIGPIPE, SIG_DFL);
    }
}

#[cfg(not(unix))]
fn restore_default_sigpipe() {}
