fn main() {
    std::process::exit(perigrain::cli::main());
}
