//! Collocation against shooting on every scene of `fixtures/scenes/` and
//! `fixtures/scenes/validation/` whose t = 0 state is a load-controlled equilibrium (a history
//! scene's at its t = 0 pressure): pole stretch, pole height and volume agree to the scene's
//! tolerance. Collocation runs alone here (no fallback to shooting): a scene it does not
//! solve must fail with a typed error and is named (the scene key then falls back to
//! shooting, which the test checks too); relaxed wrinkles (which always shoot) and
//! displacement control are left out, and counted.

use std::path::PathBuf;

use hmem_solver::{Control, Discretisation, Wrinkling, equilibrium, equilibrium_collocated};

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
