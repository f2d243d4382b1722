//! The regression net of the figures: each figure is computed at the quick resolution from
//! the scenes in `fixtures/scenes/paper/` and checked against a feature the paper states (or,
//! for `models`, docs/model.md), with the fitted reading of docs/reproduction.md. What hmem
//! does not reproduce (listed there) is not asserted.

use hmem_figures::{FigureValues, Line, Plotted, Resolution, Scenes, compute, figure};

fn quick(id: &str) -> FigureValues {
    let fig = figure(id).unwrap_or_else(|| panic!("no figure {id}"));
    compute(&fig, &Scenes::BuiltIn, &Resolution::quick()).unwrap_or_else(|e| panic!("{e}"))
}

fn line<'a>(v: &'a FigureValues, panel: usize, label: &str) -> &'a Line {
    v.line(panel, label)
        .unwrap_or_else(|| panic!("{}: panel {panel} has no curve `{label}`", v.id))
}

/// The curve's value at x, linear between its points (None outside them).
fn at(l: &Line, x: f64) -> Option<f64> {
    l.points.windows(2).find_map(|w| {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        let inside = (x0 <= x && x <= x1) || (x1 <= x && x <= x0);
        (inside && x1 != x0).then(|| y0 + (y1 - y0) * (x - x0) / (x1 - x0))
    })
}

fn last(l: &Line) -> (f64, f64) {
    *l.points.last().expect("an empty curve")
}

/// Where two profiles on the same abscissae cross (the first sign change of a − b inside).
fn crossing(a: &Line, b: &Line) -> Option<f64> {
    let d: Vec<(f64, f64)> = a
        .points
        .iter()
        .zip(&b.points)
        .map(|(p, q)| (p.0, p.1 - q.1))
        .collect();
    d.windows(2).find_map(|w| {
        let ((x0, d0), (x1, d1)) = (w[0], w[1]);
        (d0 != 0.0 && d0.signum() != d1.signum()).then(|| x0 + (x1 - x0) * d0 / (d0 - d1))
    })
}

fn increasing(values: &[f64]) -> bool {
    values.windows(2).all(|w| w[1] > w[0])
}

const POLE: [&str; 4] = ["λ1", "ξ", "σ1", "z"];

/// Fig. 11's σ2 curves for 0.02, 0.06 and 0.1 T and their pairwise crossings.
fn hoop_stress_crossings(v: &FigureValues) -> ([&Line; 3], [f64; 3]) {
    let sigma2 = |label: &str| line(v, 3, label);
    let (a, b, c) = (
        sigma2("B_applied = 0.02 T"),
        sigma2("B_applied = 0.06 T"),
        sigma2("B_applied = 0.1 T"),
    );
    let crossings =
        [crossing(a, b), crossing(b, c), crossing(a, c)].map(|x| x.expect("σ2 curves cross"));
    ([a, b, c], crossings)
}

#[test]
fn fig05_the_papers_procedure_converges_in_the_time_step() {
    let v = quick("fig05");
    // At the end of the quick runs (t* = 4) every pole quantity approaches the adaptive
    // reference as Δt* shrinks, on each radial grid.
    let t = 4.0;
    for (panel, name) in POLE.iter().enumerate() {
        let reference = at(line(&v, panel, "adaptive (reference)"), t).unwrap();
        let error = |label: &str| (at(line(&v, panel, label), t).unwrap() - reference).abs();
        let coarse = [
            error("Δt* = 0.5, ΔR* = 0.01"),
            error("Δt* = 0.2, ΔR* = 0.01"),
            error("Δt* = 0.1, ΔR* = 0.01"),
        ];
        assert!(
            coarse[0] > coarse[1] && coarse[1] > coarse[2],
            "{name}: {coarse:?}"
        );
        let fine = [
            error("Δt* = 0.1, ΔR* = 0.005"),
            error("Δt* = 0.05, ΔR* = 0.005"),
        ];
        assert!(fine[0] > fine[1], "{name}: {fine:?}");
        // Converged to well within the plot's resolution.
        assert!(fine[1] < 1e-4 * reference.abs(), "{name}: {fine:?}");
    }
}

#[test]
fn fig06_the_deflection_rises_with_the_pressure_over_the_comsol_range() {
    let v = quick("fig06");
    let l = &v.lines(0)[0];
    assert_eq!(
        l.points.len(),
        7,
        "every pressure of the range has an equilibrium"
    );
    assert!((l.points[0].0 - 0.215).abs() < 1e-12 && (last(l).0 - 0.300).abs() < 1e-12);
    let z: Vec<f64> = l.points.iter().map(|p| p.1).collect();
    assert!(increasing(&z), "{z:?}");
    // Moderate deflections, as the paper's Fig. 6b (z* between about 0.2 and 0.4).
    assert!(z[0] > 0.2 && z[z.len() - 1] < 0.4, "{z:?}");
}

#[test]
fn fig08_p09_creeps_to_equilibrium_and_p10_loses_it_near_t127() {
    let v = quick("fig08");
    for panel in 0..4 {
        for p in ["p* = 0.8", "p* = 0.9"] {
            let l = line(&v, panel, p);
            assert_eq!(l.instability, None, "{p}");
            assert!((last(l).0 - 40.0).abs() < 1e-9, "{p} reaches t* = 40");
        }
        let l = line(&v, panel, "p* = 1.0");
        let tc = l.instability.expect("p* = 1.0 loses equilibrium");
        assert!((12.5..13.0).contains(&tc), "t_c = {tc}");
        assert!((last(l).0 - tc).abs() < 1e-9, "the curve ends at t_c");
    }
    // The dashpot starts unstretched; the pole stretch settles (the paper's dash-dot line).
    let xi = line(&v, 1, "p* = 0.9");
    assert!((xi.points[0].1 - 1.0).abs() < 1e-9);
    let l = line(&v, 0, "p* = 0.9");
    let (l20, l40) = (at(l, 20.0).unwrap(), last(l).1);
    assert!(l40 > l20 && l40 - l20 < 0.02 * l40, "{l20} {l40}");
    assert!(last(line(&v, 0, "p* = 0.8")).1 < l40);
}

#[test]
fn fig09_shapes_rise_with_time_and_p10_ends_at_the_fold() {
    let v = quick("fig09");
    let pole = |l: &Line| l.points[0].1;
    let a = v.lines(0);
    assert_eq!(a.len(), 6, "t* = 0, 2, 5, 10, 20, 40");
    assert!(a.iter().all(|l| l.instability.is_none()));
    assert!(increasing(&a.iter().map(pole).collect::<Vec<_>>()));
    let b = v.lines(1);
    let fold = b.last().unwrap();
    let tc = fold
        .instability
        .expect("the p* = 1.0 shapes end with the fold state");
    assert!((12.5..13.0).contains(&tc) && fold.label.contains("equilibrium lost"));
    assert_eq!(b.len(), 6, "t* = 0, 2, 5, 10, 12 and the fold");
    assert!(increasing(&b.iter().map(pole).collect::<Vec<_>>()));
    // Each shape is clamped at the ring (z = 0 at r = k = 1).
    for l in a.iter().chain(b) {
        let (r, z) = last(l);
        assert!(
            (r - 1.0).abs() < 1e-6 && z.abs() < 1e-9,
            "{}: {r} {z}",
            l.label
        );
    }
}

#[test]
fn fig10_pole_quantities_grow_with_the_field_and_settle() {
    let v = quick("fig10");
    let labels = [
        "B_applied = 0.02 T",
        "B_applied = 0.06 T",
        "B_applied = 0.1 T",
    ];
    for (panel, name) in POLE.iter().enumerate() {
        let ends: Vec<f64> = labels
            .iter()
            .map(|l| {
                let l = line(&v, panel, l);
                assert_eq!(l.instability, None);
                last(l).1
            })
            .collect();
        assert!(increasing(&ends), "{name}: {ends:?}");
        // "When t* exceeds 12, the variations almost remain unchanged."
        for l in labels {
            let l = line(&v, panel, l);
            let (a, b) = (at(l, 12.0).unwrap(), last(l).1);
            assert!((b - a).abs() < 0.1 * b.abs(), "{name}: {a} -> {b}");
        }
    }
}

#[test]
fn fig11_hoop_stresses_cross_near_one_point_and_go_compressive_at_the_rim() {
    let v = quick("fig11");
    let ([a, _, c], crossings) = hoop_stress_crossings(&v);
    // They cross in the middle of the radius (the paper: all at r* = 0.550; here the pairwise
    // crossings spread over about 0.3–0.5, see the ignored test below).
    for x in crossings {
        assert!((0.25..0.6).contains(&x), "{crossings:?}");
    }
    // Left of the point σ2 grows with the field, right of it the trend is reversed.
    let (left, right) = (0.5 * crossings[0], 0.5 * (1.0 + crossings[0]));
    assert!(at(c, left).unwrap() > at(a, left).unwrap());
    assert!(at(c, right).unwrap() < at(a, right).unwrap());
    // σ2 < 0 near the rim under 0.1 T (the paper: from r* = 0.875 to 1), not under 0.02 T.
    assert!(last(c).1 < 0.0 && last(a).1 > 0.0);
    // λ2 = k = 1 at the rim; the membrane is stretched everywhere.
    for l in v.lines(1) {
        assert!((last(l).1 - 1.0).abs() < 1e-9);
        assert!(l.points.iter().all(|p| p.1 >= 1.0 - 1e-9));
    }
}

#[test]
fn fig11_the_papers_intersection_point_lies_where_the_hoop_stress_curves_cross() {
    let v = quick("fig11");
    let ([_, _, c], crossings) = hoop_stress_crossings(&v);
    // At finite coupling three curves need not meet in one point; the paper's r*_ip = 0.550
    // lies in the region of the pairwise crossings (docs/reproduction.md: R 0.474–0.574).
    let lo = crossings.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = crossings.iter().copied().fold(0.0, f64::max);
    assert!(
        lo - 0.01 <= 0.55 && 0.55 <= hi + 0.01 && hi - lo < 0.15,
        "{crossings:?}"
    );
    // Wrinkling from r* = 0.875 to the rim under 0.1 T (hmem: 0.869 in R).
    let onset = c
        .points
        .windows(2)
        .find_map(|w| {
            (w[0].1 >= 0.0 && w[1].1 < 0.0)
                .then(|| w[0].0 + (w[1].0 - w[0].0) * w[0].1 / (w[0].1 - w[1].1))
        })
        .expect("σ2 changes sign under 0.1 T");
    assert!((onset - 0.875).abs() < 0.015, "onset {onset}");
}

#[test]
fn fig12_the_shape_under_field_rises_with_time() {
    let v = quick("fig12");
    let lines = v.lines(0);
    assert_eq!(lines.len(), 6, "t* = 0, 2, 5, 10, 20, 40");
    let pole: Vec<f64> = lines.iter().map(|l| l.points[0].1).collect();
    assert!(increasing(&pole), "{pole:?}");
    assert!(lines.iter().all(|l| l.instability.is_none()));
}

#[test]
fn fig13_the_prestretch_removes_the_negative_hoop_stress() {
    let v = quick("fig13");
    let k1 = line(&v, 0, "B_applied = 0.1 T");
    assert!(last(k1).1 < 0.0, "k = 1, 0.1 T: compressive at the rim");
    for l in v.lines(1) {
        let min = l.points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        assert!(min > 0.0, "k = 1.1, {}: σ2 ≥ {min}", l.label);
    }
}

#[test]
fn fig14_a_stiffer_membrane_does_not_wrinkle_and_its_stresses_cross_at_the_papers_points() {
    let v = quick("fig14");
    // G = 300 kPa: σ2 stays tensile for k = 1 and k = 1.1.
    for panel in [1, 3] {
        for l in v.lines(panel) {
            assert!(
                l.points.iter().all(|p| p.1 > 0.0),
                "panel {panel}, {}",
                l.label
            );
        }
    }
    // At k = 1 the σ1 and σ2 curves of the three fields cross at the paper's points
    // (0.700, 0.653) and (0.440, 0.669) (docs/reproduction.md: hmem (0.694, 0.654) and
    // (0.439, 0.669)). At k = 1.1 they do not cross in hmem, a stated deviation.
    for (panel, r_ip, s_ip) in [(0, 0.700, 0.653), (1, 0.440, 0.669)] {
        let (a, c) = (
            line(&v, panel, "B_applied = 0.02 T"),
            line(&v, panel, "B_applied = 0.1 T"),
        );
        let x = crossing(a, c).unwrap_or_else(|| panic!("panel {panel}: no crossing"));
        let y = at(a, x).unwrap();
        assert!(
            (x - r_ip).abs() < 0.02 && (y - s_ip).abs() < 0.01,
            "panel {panel}: ({x}, {y})"
        );
    }
}

#[test]
fn fig15_the_membrane_passes_the_ring_and_settles() {
    let v = quick("fig15");
    let shapes = v.lines(0);
    let angles = v.lines(1);
    assert_eq!(shapes.len(), 5, "t* = 0, 2, 5, 10, 40");
    // "The shape may evolve beyond the boundary (r* > 1) and the angles exceed 90°".
    let end = shapes.last().unwrap();
    assert!(
        end.points.iter().any(|p| p.0 > 1.0),
        "r > 1 somewhere at t* = 40"
    );
    let phi = angles.last().unwrap();
    let steepest = phi.points.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    assert!(steepest > 90.0, "|φ| reaches {steepest}°");
    // From t* = 10 to 40 the change is small next to that from 0 to 10.
    let pole: Vec<f64> = shapes.iter().map(|l| l.points[0].1).collect();
    assert!(pole[4] - pole[3] < 0.5 * (pole[3] - pole[0]), "{pole:?}");
}

#[test]
fn fig16_a_field_along_z_makes_p09_unstable_and_earlier_for_larger_fields() {
    let v = quick("fig16");
    assert_eq!(line(&v, 0, "B_applied = 0").instability, None);
    let tc = |l: &str| line(&v, 0, l).instability;
    let (t06, t10) = (tc("B_applied = 0.06 T"), tc("B_applied = 0.1 T"));
    let (t06, t10) = (
        t06.expect("0.06 T: unstable"),
        t10.expect("0.1 T: unstable"),
    );
    assert!(t10 < t06, "{t10} < {t06}");
    // The paper: t* = 26.4 and 15.6 (hmem with the effective Br of the Ba > 0 results:
    // 28.44 and 13.60, docs/reproduction.md).
    assert!(
        (t06 - 26.4).abs() < 3.0 && (t10 - 15.6).abs() < 3.0,
        "{t06} {t10}"
    );
}

#[test]
fn fig17_reversed_fields_delay_and_then_suppress_the_instability() {
    let v = quick("fig17");
    let tc = |l: &str| line(&v, 0, l).instability;
    let t0 = tc("B_applied = 0").expect("p* = 1.0 without field is unstable");
    let t1 = tc("B_applied = −0.1 T").expect("−0.1 T: unstable");
    let t2 = tc("B_applied = −0.2 T").expect("−0.2 T: unstable");
    assert!(t0 < t1 && t1 < t2, "{t0} {t1} {t2}");
    // The paper: t* = 13, 16.8, 25.4 (hmem at the fitted G: 12.75, 16.67, 25.47).
    for (t, quoted) in [(t0, 13.0), (t1, 16.8), (t2, 25.4)] {
        assert!((t / quoted - 1.0).abs() < 0.03, "{t} for {quoted}");
    }
    assert_eq!(tc("B_applied = −0.3 T"), None, "−0.3 T: stable to t* = 40");
}

#[test]
fn fig18_a_field_along_z_enhances_the_inflation() {
    let v = quick("fig18");
    let labels = [
        "B_applied = −0.1 T",
        "B_applied = −0.06 T",
        "B_applied = −0.02 T",
        "B_applied = 0",
        "B_applied = 0.02 T",
        "B_applied = 0.06 T",
        "B_applied = 0.1 T",
    ];
    // (a) λ1 and (b) z* at the pole at t* = 40, and (d) the pole of the shapes, rise with Ba.
    for panel in [0, 1, 3] {
        let values: Vec<f64> = labels
            .iter()
            .map(|l| {
                let l = line(&v, panel, l);
                if panel == 3 { l.points[0].1 } else { last(l).1 }
            })
            .collect();
        assert!(increasing(&values), "panel {panel}: {values:?}");
    }
}

#[test]
fn fig19_the_volume_grows_with_pressure_and_field() {
    let v = quick("fig19");
    let Plotted::Map(map) = &v.panels[0].content else {
        panic!("fig19 is a map")
    };
    assert_eq!((map.pressures.len(), map.fields.len()), (7, 7));
    let mut compared = 0;
    for (j, row) in map.volume.iter().enumerate() {
        for (i, &vol) in row.iter().enumerate() {
            if !vol.is_finite() {
                continue;
            }
            if let Some(&right) = row.get(i + 1).filter(|x| x.is_finite()) {
                assert!(right > vol, "with p* at B = {}", map.fields[j]);
                compared += 1;
            }
            if let Some(&up) = map
                .volume
                .get(j + 1)
                .map(|r| &r[i])
                .filter(|x| x.is_finite())
            {
                assert!(up > vol, "with B at p* = {}", map.pressures[i]);
                compared += 1;
            }
        }
    }
    assert!(compared > 40, "only {compared} neighbours compared");
    // The row Ba = 0 is the plain membrane: V(p*) of the hyperelastic membrane, positive.
    let zero = map.fields.iter().position(|b| b.abs() < 1e-12).unwrap();
    assert!(map.volume[zero].iter().all(|v| v.is_finite() && *v > 0.0));
}

#[test]
fn models_disagree_in_the_sign_of_the_field_effect() {
    let v = quick("models");
    // docs/model.md: a positive coupling inflates more under qu2024, resists inflation under
    // zhao2019 and flattens under yan2023. Compare the pole heights at the first pressure.
    let z = |panel: usize, label: &str| line(&v, panel, label).points[0].1;
    let (minus, zero, plus) = ("B_applied = −0.02 T", "B_applied = 0", "B_applied = 0.02 T");
    assert!(
        z(0, plus) > z(0, zero) && z(0, zero) > z(0, minus),
        "qu2024"
    );
    // Panels (b)-(e): zhao2019 and yan2023, free and normal fibre.
    for panel in [1, 2, 3, 4] {
        assert!(
            z(panel, plus) < z(panel, zero) && z(panel, zero) < z(panel, minus),
            "panel {panel}"
        );
    }
    // Without field the models and fibres are the same membrane.
    let base: Vec<f64> = (0..5).map(|p| z(p, zero)).collect();
    assert!(base.iter().all(|b| (b - base[0]).abs() < 1e-9), "{base:?}");
    // The free fibre lowers the energy by O(m²) for either sign of the field, so the
    // membrane inflates a little more than with the normal fibre, at every pressure.
    let mut largest: f64 = 0.0;
    for (free, normal) in [(1, 3), (2, 4)] {
        for b in [minus, plus] {
            let (f, n) = (line(&v, free, b), line(&v, normal, b));
            for (pf, pn) in f.points.iter().zip(&n.points) {
                let rel = (pf.1 - pn.1) / pn.1;
                assert!(
                    rel > 0.0 && rel < 1e-2,
                    "panels {free}/{normal} at {b}: {pf:?} vs {pn:?}"
                );
                largest = largest.max(rel);
            }
        }
    }
    eprintln!("largest relative change of z* from the free fibre: {largest:.2e}");
}

#[test]
fn wrinkling_relaxed_carries_no_compression_and_moves_the_front_inward() {
    let v = quick("wrinkling");
    // (a) Flagged, the rim is in hoop compression; relaxed, σ2 = 0 in the zone, ≥ 0 elsewhere.
    let flagged = line(&v, 0, "flagged (paper)");
    let relaxed = line(&v, 0, "relaxed");
    assert!(last(flagged).1 < -0.1, "{:?}", last(flagged));
    assert!(relaxed.points.iter().all(|p| p.1 >= 0.0));
    assert_eq!(last(relaxed).1, 0.0);
    // (b) The material hoop stretch equals r/R where taut and exceeds it in the zone.
    let geometric = line(&v, 1, "relaxed: r/R");
    let material = line(&v, 1, "relaxed: material");
    for (g, m) in geometric.points.iter().zip(&material.points) {
        assert!(m.1 >= g.1, "{g:?} {m:?}");
    }
    assert!(last(material).1 > last(geometric).1 + 0.05);
    assert_eq!(material.points[0], geometric.points[0]);
    // (c) The front moves outward under creep in both models (the paper: 0.875 to 0.915 by
    // t* = 40); the relaxed zone starts further in.
    let front = |label: &str| line(&v, 2, label);
    for l in [front("flagged (paper)"), front("relaxed")] {
        assert!(last(l).1 > l.points[0].1 + 0.02, "{:?}", l.points);
    }
    assert!(last(front("relaxed")).1 < last(front("flagged (paper)")).1);
}
