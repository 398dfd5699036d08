//! The `synapse` binary: a thin shell over the library's command-line front end.

fn main() {
    std::process::exit(synapse::cli::main());
}
