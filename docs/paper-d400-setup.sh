# Sourced by the docs/paper-d400-*.sh scripts (from the repository root):
# builds the release binary and makes the paper's packing once, 947 175
# grains, ~6 min on 2 cores. Sets `bin` (the binary) and `pk` (the packing).
bin=target/release/shockjet
cargo build --release --quiet
pk=out/packings/d400-w400.h5
mkdir -p out/packings
[ -f "$pk" ] || "$bin" --threads 2 pack cases/paper-d400.toml --out "$pk" > /dev/null
