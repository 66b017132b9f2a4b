//! Print the benchmarks' clutter world with N pieces (benches/common/clutter.rs) as a facts file, for scripts/compare-planners: `cargo run --release --example clutter_world -- N`.

#[path = "../benches/common/clutter.rs"]
mod clutter;

fn main() {
    let n: usize = match std::env::args().nth(1).map(|a| a.parse()) {
        Some(Ok(n)) if n >= 4 => n,
        _ => {
            eprintln!("usage: clutter_world N   (N >= 4 pieces: the base, wheel, crate and peg, and N - 4 boxes)");
            std::process::exit(2);
        }
    };
    print!("# The benchmarks' clutter world with {n} pieces (benches/common/clutter.rs).\nepisode clutter{n} {{\n{} goal(WheelAndPegAssembly(A, C)).\n}}\n", clutter::clutter_pieces(n));
}
