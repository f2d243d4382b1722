use hmem_physics::{Material, Membrane, NoField};
use hmem_solver::{Meridian, Unrelaxed, Shooting, rk::Stats, uniform_grid};
fn time<T>(n: usize, mut f: impl FnMut() -> T) -> std::time::Duration { let t = std::time::Instant::now(); for _ in 0..n { std::hint::black_box(f()); } t.elapsed() / n as u32 }
fn main() {
    let m = Membrane::new(Material::hyperelastic(), NoField);
    let f = Unrelaxed { len: 0 };
    let mer = Meridian { membrane: &m, field: &f, prestretch: 1.0 };
    let l0 = 1.113149101142; let p = 0.6; let tol = 1e-8 * 0.05;
    let mut st = Stats::default();
    println!("plain shot {:?}", time(2000, || { st = Stats::default(); mer.shoot(l0, p, tol, &[], None, &mut st).unwrap().radius })); println!("  {st:?}");
    println!("sensitive shot {:?}", time(2000, || { st = Stats::default(); mer.shoot_sensitive(l0, p, tol, &mut st).unwrap().0.radius })); println!("  {st:?}");
    let s = Shooting::new(Meridian { membrane: &m, field: &f, prestretch: 1.0 }, 1e-8).unwrap();
    let g = uniform_grid(101);
    println!("state 101 {:?}", time(500, || s.state(l0, p, &g).unwrap().pole_height));
    s.stats.set(Stats::default());
    println!("pole_stretch_at {:?}", time(500, || s.pole_stretch_at(p, None, None).unwrap())); println!("  {:?}", s.stats.get());
    println!("sphere guess {:?}", time(500, || hmem_solver::sphere::pole_stretch(&m, 1.0, 0.6)));
}
