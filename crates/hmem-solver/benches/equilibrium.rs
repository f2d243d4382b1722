//! One equilibrium at tolerance 1e-8 (load control, P = 0.6, k = 1), with and without a
//! magnet term, and the limit point. Run: `cargo bench -p hmem-solver`.

use criterion::{Criterion, criterion_group, criterion_main};
use hmem_physics::{Material, Membrane, NoField, Qu2024, Zhao2019};
use hmem_solver::{Meridian, Shooting, Unrelaxed, uniform_grid};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let field = Unrelaxed::of(&Membrane::new(Material::hyperelastic(), NoField));
    let grid = uniform_grid(101);
    let plain = Membrane::new(Material::hyperelastic(), NoField);
    let qu = Membrane::new(Material::hyperelastic(), Qu2024 { kappa: 0.1 });
    let zhao = Membrane::new(Material::hyperelastic(), Zhao2019 { m: 0.1 });
    macro_rules! equilibrium {
        ($name:expr, $m:expr) => {
            c.bench_function($name, |b| {
                let s = Shooting::new(
                    Meridian {
                        membrane: &$m,
                        field: &field,
                        prestretch: 1.0,
                    },
                    1e-8,
                )
                .unwrap();
                b.iter(|| {
                    s.equilibrium_at(black_box(0.6), None, None, &grid)
                        .unwrap()
                        .pole_height
                })
            });
        };
    }
    equilibrium!("equilibrium P=0.6 tol=1e-8 (no field)", plain);
    equilibrium!("equilibrium P=0.6 tol=1e-8 (qu2024)", qu);
    equilibrium!("equilibrium P=0.6 tol=1e-8 (zhao2019)", zhao);
    c.bench_function("limit point tol=1e-8 (no field)", |b| {
        let s = Shooting::new(
            Meridian {
                membrane: &plain,
                field: &field,
                prestretch: 1.0,
            },
            1e-8,
        )
        .unwrap();
        b.iter(|| s.limit_point().unwrap().pressure)
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
