//! The clutter world the emulator and planning benchmarks share: the paper's base, wheel under
//! a crate and peg, and `n - 4` boxes on a grid (stacked on the first ones when it is full).

/// The pieces and placements of the `n`-piece clutter world, as lines of an episode block.
pub fn clutter_pieces(n: usize) -> String {
    let mut s = String::from(
        " piece(A, base_block).\n piece(C, wheel).\n piece(D, peg).\n piece(Crate, block(50, 50, 20)).\n\
         place(A, pose([0, 0, 20])).\n place(C, pose([-200, -200, 10])).\n place(Crate, pose([-200, -200, 30])).\n place(D, pose([200, -200, 0])).\n",
    );
    let mut k = 0;
    'outer: for gy in 0..8 {
        for gx in 0..8 {
            if k + 4 >= n {
                break 'outer;
            }
            let (x, y) = (-270.0 + gx as f64 * 75.0, 60.0 + gy as f64 * 30.0);
            if y > 280.0 {
                continue;
            }
            s.push_str(&format!(" piece(Box{k}, block(20, 20, 20)).\n place(Box{k}, pose([{x}, {y}, 10])).\n"));
            k += 1;
        }
    }
    // more clutter stacked on the first boxes when the grid is full
    let mut j = 0;
    while k + 4 < n {
        s.push_str(&format!(" piece(Box{k}, block(16, 16, 10)).\n place(Box{k}, pose([{}, {}, 25])).\n", -270.0 + (j % 8) as f64 * 75.0, 60.0 + (j / 8) as f64 * 30.0));
        k += 1;
        j += 1;
    }
    s
}
