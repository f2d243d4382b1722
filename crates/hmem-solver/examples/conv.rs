use hmem_solver::{Control, Problem, solve};
use hmem_physics::Material;
fn main() {
    let pr = |tol| Problem { prestretch: 1.0, control: Control::Pressure(0.9), material: Material::hyperelastic(), magnet: None, tolerance: tol, output_points: 3 };
    let r = solve(&pr(1e-13)).unwrap();
    for tol in [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11] {
        let t = std::time::Instant::now();
        let a = solve(&pr(tol)).unwrap();
        println!("{tol:e}: h err {:.2e} l0 err {:.2e} V err {:.2e} Plim err {:.2e} est {:.2e} {:?} {:?}", (a.equilibrium.pole_height/r.equilibrium.pole_height - 1.0).abs(), (a.equilibrium.pole_stretch/r.equilibrium.pole_stretch-1.0).abs(), (a.equilibrium.volume/r.equilibrium.volume-1.0).abs(), (a.limit.pressure/r.limit.pressure-1.0).abs(), a.error_estimate, t.elapsed(), a.stats);
    }
}
