use clap::Parser;

/// Large blocks on transparent huge pages (see `shockjet::alloc`).
#[global_allocator]
static ALLOC: shockjet::alloc::HugePageAlloc = shockjet::alloc::HugePageAlloc;

fn main() {
    let cli = shockjet::cli::Cli::parse();
    if let Err(e) = shockjet::cli::dispatch(cli) {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
