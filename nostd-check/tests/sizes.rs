//! `size_of` the controller and its state for laws (9) and (21) at N = 2, f32 and f64, asserted
//! against the table of the README's section "Deploying a controller: no_std" (so the README
//! cannot go stale).

use asmc_core::FeedbackController;
use core::mem::size_of;
use nostd_check::{Law21, Law9};

type State<L, T> = <L as FeedbackController<T, 2>>::State;

/// `(law, scalar, controller bytes, state bytes)`.
fn sizes() -> [(&'static str, &'static str, usize, usize); 4] {
    [
        (
            "(9)",
            "f32",
            size_of::<Law9<f32>>(),
            size_of::<State<Law9<f32>, f32>>(),
        ),
        (
            "(9)",
            "f64",
            size_of::<Law9<f64>>(),
            size_of::<State<Law9<f64>, f64>>(),
        ),
        (
            "(21)",
            "f32",
            size_of::<Law21<f32>>(),
            size_of::<State<Law21<f32>, f32>>(),
        ),
        (
            "(21)",
            "f64",
            size_of::<Law21<f64>>(),
            size_of::<State<Law21<f64>, f64>>(),
        ),
    ]
}

#[test]
fn sizes_match_the_readme() {
    let readme = include_str!("../../README.md");
    let rows: Vec<String> = sizes()
        .iter()
        .map(|(law, scalar, controller, state)| {
            format!("| {law} | `{scalar}` | {controller} | {state} |")
        })
        .collect();
    println!("{}", rows.join("\n"));
    let missing: Vec<&String> = rows
        .iter()
        .filter(|r| !readme.contains(r.as_str()))
        .collect();
    assert!(
        missing.is_empty(),
        "README.md lacks the rows {missing:?} (the sizes changed: update the table)"
    );
}
