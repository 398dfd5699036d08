//! The Felzenszwalb–Huttenlocher distance transform against brute force.

use proptest::prelude::*;
use synapse::scene::{squared_brute_force, Edt, RowCells};

proptest! {
    #[test]
    fn edt_matches_brute_force(rows in 1usize..24, cols in 1usize..24, density in 0.0f64..0.3, seed in any::<u64>()) {
        // A cheap deterministic pattern from the seed, so shrinking keeps the grid stable.
        let mut state = seed;
        let sites: Vec<bool> = (0..rows * cols)
            .map(|_| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((state >> 33) as f64 / (1u64 << 31) as f64) < density
            })
            .collect();
        let mut out = Vec::new();
        Edt::new().squared(&sites, rows, cols, &mut out);
        let expected = squared_brute_force(&sites, rows, cols);
        prop_assert_eq!(&out, &expected);
        // Evaluated at a third of the cells only (picked from the seed): exact there.
        let wanted: Vec<bool> = (0..rows * cols).map(|i| (i as u64 ^ seed).is_multiple_of(3)).collect();
        let mut sparse = Vec::new();
        Edt::new().squared_at(&sites, rows, cols, &RowCells::from_mask(&wanted, rows, cols), &mut sparse);
        for i in (0..rows * cols).filter(|&i| wanted[i]) {
            prop_assert_eq!(sparse[i], expected[i], "cell {}", i);
        }
    }
}

#[test]
fn no_sites_gives_infinity_and_one_site_gives_exact_squares() {
    let mut out = Vec::new();
    let mut edt = Edt::new();
    edt.squared(&[false; 12], 3, 4, &mut out);
    assert!(out.iter().all(|d| d.is_infinite()));
    let mut sites = vec![false; 12];
    sites[5] = true; // row 1, col 1
    edt.squared(&sites, 3, 4, &mut out);
    assert_eq!(
        out,
        vec![2.0, 1.0, 2.0, 5.0, 1.0, 0.0, 1.0, 4.0, 2.0, 1.0, 2.0, 5.0]
    );
}
