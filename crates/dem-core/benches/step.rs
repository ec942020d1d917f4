//! Criterion benchmark of the stepper on a bonded, jittered-lattice block (the realistic
//! packed specimen is benchmarked by `cargo xtask bench step`, which uses dem-pack).
//! Sizes: 10k and 67k disks (the paper's UCS specimen count), one and two threads.
#![allow(missing_docs)] // criterion_group! generates undocumented items

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use dem_core::{Stepper, WorldConfig};

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    group.sample_size(10);
    for side in [100usize, 259] {
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let mut world = common::lattice_world(side, side, 11.25e-6, 1, WorldConfig::default());
            common::shake(&mut world, 0.1, 2);
            let mut stepper = Stepper::new();
            pool.install(|| stepper.run(&mut world, 10).unwrap());
            let n = world.particles().len() as u64;
            group.throughput(Throughput::Elements(n * 10));
            group.bench_with_input(BenchmarkId::new(format!("{threads}-thread"), n), &n, |b, _| {
                b.iter(|| pool.install(|| stepper.run(&mut world, 10).unwrap()))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
