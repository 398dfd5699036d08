//! Parse + check of the prelude and of the contingency example (the whole front end).

use criterion::{criterion_group, criterion_main, Criterion};
use synapse::load::compile_str;
use synapse::syntax::parse_file;

const PRELUDE: &str = include_str!("../stdlib/prelude.syn");
const CONTINGENCY: &str = include_str!("../examples/contingency.syn");

fn frontend(c: &mut Criterion) {
    c.bench_function("parse prelude", |b| b.iter(|| parse_file(0, PRELUDE)));
    c.bench_function("parse+check contingency (with prelude)", |b| {
        b.iter(|| {
            let compiled = compile_str("contingency.syn", CONTINGENCY);
            assert!(!compiled.has_errors());
            compiled
        })
    });
}

criterion_group!(benches, frontend);
criterion_main!(benches);
