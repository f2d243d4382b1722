//! Collocation against shooting on every scene of `fixtures/scenes/` and
//! `fixtures/scenes/validation/` whose t = 0 state is a load-controlled equilibrium (a history
//! scene's at its t = 0 pressure): pole stretch, pole height and volume agree to the scene's
//! tolerance. Collocation runs alone here (no fallback to shooting): a scene it does not
//! solve must fail with a typed error and is named (the scene key then falls back to
//! shooting, which the test checks too); relaxed wrinkles (which always shoot) and
//! displacement control are left out, and counted.

use std::path::PathBuf;

use hmem_solver::{
    Control, Discretisation, Wrinkling, equilibrium, equilibrium_collocated, limit_point,
    limit_point_collocated,
};

fn scenes(dir: &str) -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(dir);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    files
}

/// Compares the two discretisations on every scene of `dir`; returns (compared, left out,
/// the scenes collocation alone does not solve).
fn compare(dir: &str) -> (usize, usize, Vec<String>) {
    let (mut compared, mut left_out) = (0, 0);
    let mut unsolved = Vec::new();
    for file in scenes(dir) {
        let scene = hmem_io::load_scene(&file).unwrap_or_else(|e| panic!("{e}"));
        let mut problem = scene.to_problem().unwrap_or_else(|e| panic!("{e}"));
        let name = file.file_name().map(|n| n.to_string_lossy().into_owned());
        if !matches!(problem.control, Control::Pressure(p) if p != 0.0)
            || problem.wrinkling == Wrinkling::Relaxed
        {
            left_out += 1;
            continue;
        }
        problem.solver = Discretisation::Shooting;
        let shot = equilibrium(&problem, None).unwrap_or_else(|e| panic!("{name:?}: {e}"));
        let (col, stats) = match equilibrium_collocated(&problem) {
            Ok(c) => c,
            Err(e) => {
                // The scene key falls back to shooting: the same answer as shooting's.
                problem.solver = Discretisation::Collocation;
                let keyed = equilibrium(&problem, None).unwrap_or_else(|e| panic!("{name:?}: {e}"));
                assert_eq!(keyed.pole_height, shot.pole_height, "{name:?}: {e}");
                unsolved.push(name.unwrap_or_default());
                continue;
            }
        };
        let tol = problem.tolerance;
        for (what, c, s) in [
            ("pole stretch", col.pole_stretch, shot.pole_stretch),
            ("pole height", col.pole_height, shot.pole_height),
            ("volume", col.volume, shot.volume),
        ] {
            assert!(
                (c - s).abs() <= tol * s.abs(),
                "{name:?} {what}: collocation {c} vs shooting {s} (tol {tol}, degree {})",
                stats.degree
            );
        }
        // The fields too, at the output points: r and z to the tolerance of the meridian.
        assert_eq!(col.fields.radius, shot.fields.radius);
        for (i, (c, s)) in col.fields.z.iter().zip(&shot.fields.z).enumerate() {
            assert!(
                (c - s).abs() <= tol * shot.pole_height.abs(),
                "{name:?} z[{i}]: {c} vs {s}"
            );
        }
        // Through the scene key, the same answer as collocation alone.
        problem.solver = Discretisation::Collocation;
        let keyed = equilibrium(&problem, None).unwrap_or_else(|e| panic!("{name:?}: {e}"));
        assert_eq!(keyed.pole_height, col.pole_height, "{name:?}");
        compared += 1;
    }
    (compared, left_out, unsolved)
}

#[test]
fn reference_scenes_agree_with_shooting() {
    let (compared, left_out, unsolved) = compare("");
    // 12 scenes, one of them under displacement control.
    assert_eq!(
        (compared, left_out, unsolved.len()),
        (11, 1, 0),
        "{compared} compared, {left_out} left out, unsolved {unsolved:?}"
    );
}

#[test]
fn validation_scenes_agree_with_shooting() {
    let (compared, left_out, unsolved) = compare("validation");
    // The relaxed scenes shoot. yan2023 at m = −0.5, P = 0.3 (an opposing field strong enough
    // to nearly flip the rim) is beyond collocation's Newton from the spherical cap: a known
    // gap, solved by the fallback to shooting.
    assert_eq!(
        (compared, left_out, unsolved.clone()),
        (40, 5, vec!["flagged_yan2023_cm05_creep.json".to_string()]),
        "{compared} compared, {left_out} left out, unsolved {unsolved:?}"
    );
}

/// The limit point by collocation's extended system (alone, no fallback) against shooting's
/// scan on every flagged scene of `dir` (the t = 0 membrane of a history scene, whatever its
/// control): the limit pressure to the scene's tolerance, the pole stretch, pole height and
/// volume of the fold to the precision shooting locates it to.
/// Returns (compared, left out, the scenes the extended system does not solve).
fn compare_limits(dir: &str) -> (usize, usize, Vec<String>) {
    let (mut compared, mut left_out) = (0, 0);
    let mut unsolved = Vec::new();
    for file in scenes(dir) {
        let scene = hmem_io::load_scene(&file).unwrap_or_else(|e| panic!("{e}"));
        let mut problem = scene.to_problem().unwrap_or_else(|e| panic!("{e}"));
        let name = file.file_name().map(|n| n.to_string_lossy().into_owned());
        if problem.wrinkling == Wrinkling::Relaxed {
            left_out += 1;
            continue;
        }
        problem.solver = Discretisation::Shooting;
        let shot = limit_point(&problem).unwrap_or_else(|e| panic!("{name:?}: {e}"));
        let Ok((col, stats)) = limit_point_collocated(&problem) else {
            problem.solver = Discretisation::Collocation;
            let keyed = limit_point(&problem).unwrap_or_else(|e| panic!("{name:?}: {e}"));
            assert_eq!(keyed, shot, "{name:?}: the fallback is shooting's");
            unsolved.push(name.unwrap_or_default());
            continue;
        };
        let tol = problem.tolerance;
        // Shooting locates the fold's pole stretch by Brent's method to 1e-3 √tol λ0 (P is
        // flat there; `shooting.rs`), and the pole height and volume of its fold with it;
        // collocation's own accuracy there is checked against a polished shot in the
        // solver's tests.
        let located = tol.max(1e-3 * tol.sqrt());
        for (what, c, s, bar) in [
            ("limit pressure", col.pressure, shot.pressure, tol),
            ("pole stretch", col.pole_stretch, shot.pole_stretch, located),
            ("pole height", col.pole_height, shot.pole_height, located),
            ("volume", col.volume, shot.volume, located),
        ] {
            assert!(
                (c - s).abs() <= bar * s.abs(),
                "{name:?} {what}: collocation {c} vs shooting {s} (tol {tol}, degree {})",
                stats.degree
            );
        }
        // Through the scene key, the same answer as collocation alone.
        problem.solver = Discretisation::Collocation;
        let keyed = limit_point(&problem).unwrap_or_else(|e| panic!("{name:?}: {e}"));
        assert_eq!(keyed, col, "{name:?}");
        compared += 1;
    }
    (compared, left_out, unsolved)
}

#[test]
fn reference_limit_points_agree_with_shooting() {
    let (compared, left_out, unsolved) = compare_limits("");
    // 12 scenes, all flagged.
    assert_eq!(
        (compared, left_out, unsolved.len()),
        (12, 0, 0),
        "{compared} compared, {left_out} left out, unsolved {unsolved:?}"
    );
}

#[test]
fn validation_limit_points_agree_with_shooting() {
    let (compared, left_out, unsolved) = compare_limits("validation");
    // The relaxed scenes shoot; the extended system solves every other one, yan2023 at
    // m = −0.5 too (its scan starts from the flat state, not from a cap at the load).
    assert_eq!(
        (compared, left_out, unsolved.clone()),
        (41, 5, Vec::<String>::new()),
        "{compared} compared, {left_out} left out, unsolved {unsolved:?}"
    );
}

/// Displacement control by collocation against a shot at 1e-12 (shooting at the scene's
/// tolerance misses it by up to 1.1 times the tolerance at the fold, λ0 = 2.2: volume
/// 2.8035140987 against 2.8035140689 at tolerance 1e-8, where collocation is 2.4e-11 off):
/// the scene given by its pole stretch, and pole stretches through the fold.
#[test]
fn displacement_control_agrees_with_shooting() {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes/pole_stretch_1p5.json");
    let scene = hmem_io::load_scene(&file).unwrap_or_else(|e| panic!("{e}"));
    let mut problem = scene.to_problem().unwrap_or_else(|e| panic!("{e}"));
    let tol = problem.tolerance;
    for l0 in [1.5, 1.9, 2.2, 2.5, 3.0] {
        problem.control = Control::PoleStretch(l0);
        problem.solver = Discretisation::Shooting;
        let shot = equilibrium(
            &hmem_solver::Problem {
                tolerance: 1e-12,
                ..problem.clone()
            },
            None,
        )
        .unwrap_or_else(|e| panic!("{l0}: {e}"));
        problem.solver = Discretisation::Collocation;
        let col = equilibrium(&problem, None).unwrap_or_else(|e| panic!("{l0}: {e}"));
        for (what, c, s) in [
            ("pressure", col.pressure, shot.pressure),
            ("pole height", col.pole_height, shot.pole_height),
            ("volume", col.volume, shot.volume),
        ] {
            assert!(
                (c - s).abs() <= tol * s.abs(),
                "λ0 = {l0} {what}: collocation {c} vs shooting {s} (tol {tol})"
            );
        }
        assert_eq!(col.fields.radius, shot.fields.radius);
        for (i, (c, s)) in col.fields.z.iter().zip(&shot.fields.z).enumerate() {
            assert!(
                (c - s).abs() <= tol * shot.pole_height.abs(),
                "λ0 = {l0} z[{i}]: {c} vs {s}"
            );
        }
    }
}

/// The creep histories of the flagged validation scenes with their stages and folds
/// collocated against the same histories shot: every row both record (pole height, volume,
/// limit pressure) to the scene's tolerance, and the instability time to twice it (each
/// locates t_c to tol · t_c).
#[test]
fn validation_histories_agree_with_shooting() {
    let mut compared = 0;
    for file in scenes("validation") {
        let scene = hmem_io::load_scene(&file).unwrap_or_else(|e| panic!("{e}"));
        let job = scene.to_job().unwrap_or_else(|e| panic!("{e}"));
        let name = file.file_name().map(|n| n.to_string_lossy().into_owned());
        let Some(spec) = &job.history else { continue };
        if job.problem.wrinkling == Wrinkling::Relaxed {
            continue;
        }
        let run = |solver| {
            let problem = hmem_solver::Problem {
                solver,
                ..job.problem.clone()
            };
            hmem_solver::history(&problem, spec, &mut |_| {})
                .unwrap_or_else(|e| panic!("{name:?} {solver:?}: {e}"))
        };
        let (shot, col) = (
            run(Discretisation::Shooting),
            run(Discretisation::Collocation),
        );
        let tol = job.problem.tolerance;
        // Every row at a time both record, but the fold state at t_c (its time and so its
        // pole stretch are known to the location of t_c only).
        let tc = shot.instability.as_ref().map(|i| i.time);
        let mut common = 0;
        for c in &col.points {
            let Some(s) = shot.points.iter().find(|s| s.time == c.time) else {
                continue;
            };
            let t = s.time;
            if Some(t) == tc || Some(c.time) == col.instability.as_ref().map(|i| i.time) {
                continue;
            }
            for (what, c, s) in [
                ("pole height", c.pole_height, s.pole_height),
                ("volume", c.volume, s.volume),
                (
                    "limit pressure",
                    c.limit_pressure.unwrap_or(0.0),
                    s.limit_pressure.unwrap_or(0.0),
                ),
            ] {
                assert!(
                    (c - s).abs() <= tol * s.abs(),
                    "{name:?} {what} at t = {t}: collocation {c} vs shooting {s} (tol {tol})",
                );
            }
            common += 1;
        }
        assert!(common >= 2, "{name:?}: {common} common rows");
        match (&shot.instability, &col.instability) {
            (Some(s), Some(c)) => assert!(
                (c.time - s.time).abs() <= 2.0 * tol * s.time,
                "{name:?} t_c: {} vs {}",
                c.time,
                s.time
            ),
            (None, None) => {}
            (s, c) => panic!("{name:?}: shooting {s:?}, collocation {c:?}"),
        }
        compared += 1;
    }
    // Every flagged history scene of the validation set.
    assert_eq!(compared, 16, "{compared} histories compared");
}
