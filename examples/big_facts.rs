//! Writes a facts file of N megabytes of varied top-level facts (`p7(k123, 455.3, foo42).`, 21 predicates, one a line) to standard output, for measuring loads of large files.
//!
//! `cargo run --release --example big_facts -- 50 > /tmp/big50.robbie`, then
//! `/usr/bin/time -f "%e s %M KB" target/release/robbie --store $(mktemp -d)/s load /tmp/big50.robbie`.
//! A second argument (a number) varies the constants, so a second file adds other clauses.

use std::io::Write;

fn main() -> std::io::Result<()> {
    let mut args = std::env::args().skip(1);
    let megabytes: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(1.0);
    let variant: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(0);
    let limit = (megabytes * 1_000_000.0) as usize;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let (mut written, mut n) = (0usize, 0u64);
    while written < limit {
        // a cheap deterministic spread of the numbers (no RNG crate needed)
        let h = (n ^ (variant << 40)).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 33;
        let line = match n % 3 {
            0 => format!("p{}(k{}, {}.{}, foo{}).\n", n % 21, n + variant * 10_000_000, h % 1000, h % 10, h % 97),
            1 => format!("p{}(k{}, bar{}).\n", n % 21, n + variant * 10_000_000, h % 89),
            _ => format!("p{}(k{}, {}, [{}, {}]).\n", n % 21, n + variant * 10_000_000, h % 5000, h % 7, h % 11),
        };
        out.write_all(line.as_bytes())?;
        written += line.len();
        n += 1;
    }
    out.flush()
}
