//! Criterion benchmark of the static UCS solve ([`dem_tests::elastic::run_static_ucs`]) on
//! the paper's 2 x 4 mm specimen at F = 1 (about 67k disks, Table 2 material): the initial
//! tangent (contact states kept) and the load-stepped active set (contacts following the
//! load). The specimen is packed once, outside the timing.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{criterion_group, criterion_main, Criterion};
use dem_pack::{pack, PackSpec};
use dem_static::ContactMode;
use dem_tests::elastic::{run_static_ucs, StaticUcsConfig};

fn bench_static_ucs(c: &mut Criterion) {
    let specimen = pack(&PackSpec { resolution: 1.0, seed: 1, ..PackSpec::default() }).expect("packing");
    let mut group = c.benchmark_group("static_ucs");
    group.sample_size(10);
    let particles = specimen.world.particles().len();
    for (name, contacts) in [("tangent", ContactMode::InitialTangent), ("active_set", ContactMode::ActiveSet)]
    {
        let config = StaticUcsConfig { contacts, ..StaticUcsConfig::default() };
        group.bench_function(format!("{name}/{particles}"), |b| {
            b.iter(|| run_static_ucs(&specimen, &config).expect("static solve"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_static_ucs);
criterion_main!(benches);
