use hmem_physics::{Material, MaxwellBranch};
use hmem_solver::*;
fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let (p, end, tol, dt) = (a[0], a[1], a[2], a.get(3).copied().unwrap_or(0.0));
    let problem = Problem { prestretch: 1.0, control: Control::Pressure(p), material: Material::with_branches(vec![MaxwellBranch{fraction:0.5, relaxation_time:1.0}]).unwrap(), magnet: None, tolerance: tol, output_points: 51 };
    let method = if dt > 0.0 { Method::Qu2024 { time_step: dt, radial_steps: a[4] as usize } } else { Method::Adaptive };
    let spec = HistorySpec { end, outputs: vec![5.0, 10.0, 20.0], pressure: Program::constant(p), coupling: None, method };
    let t = std::time::Instant::now();
    let h = history(&problem, &spec, &mut |_| {}).unwrap();
    println!("{:?} stats {:?}", t.elapsed(), h.stats);
    for (t, s) in h.snapshot_times.iter().zip(&h.snapshots) { println!("t={t} h={:.12}", s.pole_height); }
    let l = h.points.last().unwrap();
    println!("last t={} h={:.12} plim={}", l.time, l.pole_height, l.limit_pressure);
    println!("instability {:?}", h.instability.map(|i| (i.time, i.state.pole_stretch, i.state.pressure)));
}
