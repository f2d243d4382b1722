//! hmem against the committed FEniCSx fixtures, with no Python needed. The comparison table
//! is kept as an insta snapshot, so a change that moves a number shows the move in review.

use std::path::PathBuf;

use hmem_validation::{Check, compare, table, thin_solid, thin_solid_table};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn hmem_agrees_with_the_fenicsx_fixtures() {
    let rows = compare(
        &root().join("fixtures/scenes/validation"),
        &root().join("fixtures/fenicsx"),
        &[],
        2,
    )
    .unwrap();
    assert!(rows.len() > 80, "only {} quantities compared", rows.len());
    let text = table(&rows);
    let failed: Vec<_> = rows.iter().filter(|r| !r.passed()).collect();
    assert!(
        failed.is_empty(),
        "misses:\n{}",
        table(&failed.into_iter().cloned().collect::<Vec<_>>())
    );
    // The snapshot keeps values to 10 digits and differences to one digit above 1e-10 (below
    // that they are round-off of the two solvers), so review shows any real move. A reported
    // row shows hmem's change under a 10x looser tolerance instead of a tolerance.
    let mut snap = String::new();
    let digit = |x: f64| {
        if x.abs() < 1e-10 {
            "<1e-10".to_string()
        } else {
            format!("{x:.0e}")
        }
    };
    for r in &rows {
        let diff = digit(r.relative_difference);
        let check = match r.check {
            Check::Tolerance(tol) => format!("tol {tol:.0e}"),
            Check::Reported { hmem_change } => format!("reported, hmem Δ {}", digit(hmem_change)),
        };
        snap.push_str(&format!(
            "{:<28} {:<26} hmem {:.10e}  fenicsx {:.10e}  diff {diff:>6}  {check}\n",
            r.scene, r.quantity, r.hmem, r.fenicsx
        ));
    }
    // Relaxed wrinkling is compared (t = 0 and creep) for qu2024 and yan2023.
    for scene in ["relaxed_qu2024_cp05_creep", "relaxed_yan2023_cm05_creep"] {
        assert!(
            rows.iter()
                .any(|r| r.scene == scene && r.quantity.starts_with("wrinkle_start@t=")),
            "{scene}: no zone boundary compared"
        );
    }
    insta::assert_snapshot!("fenicsx_comparison", snap);
    println!("{text}");
}

#[test]
fn the_thin_solid_approaches_the_membrane_linearly_in_thickness() {
    let cases = thin_solid(&root().join("fixtures/fenicsx/thin_solid.json")).unwrap();
    assert!(cases.len() >= 6);
    for c in &cases {
        assert_eq!(c.thickness.len(), 3, "{}: three thicknesses", c.case);
        if c.expected_linear {
            assert!(
                c.scales_linearly(),
                "{} {}: ratios {:?}",
                c.case,
                c.time,
                c.ratios
            );
        }
    }
    // Every magnet model with the free fibre is checked at t = 0 and in creep; the normal
    // fibre of zhao2019 and yan2023 does not converge.
    for model in ["qu2024", "zhao2019", "yan2023"] {
        for creep in [false, true] {
            assert!(
                cases.iter().any(|c| c.case.contains(model)
                    && c.fibre == "free"
                    && (c.time != "t=0") == creep
                    && c.scales_linearly()),
                "{model}, creep {creep}: no converging thin-solid comparison"
            );
        }
    }
    for c in cases.iter().filter(|c| c.fibre == "normal") {
        assert!(
            !c.scales_linearly(),
            "{} {}: the normal fibre converged",
            c.case,
            c.time
        );
    }
    insta::assert_snapshot!("thin_solid", thin_solid_table(&cases));
}
