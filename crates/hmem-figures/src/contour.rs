//! Contour lines of a function sampled on a rectangular grid, by marching squares: in each
//! cell the level crosses the edges whose ends lie on either side of it (found by linear
//! interpolation); the two saddle cases are told apart by the mean of the four corners.
//! Cells with a NaN corner (no equilibrium there) are skipped.

/// A piece of a contour line: two points (x, y).
pub type Segment = [(f64, f64); 2];

/// The segments of the level `level` of `values[j][i]`, sampled at `(xs[i], ys[j])`.
pub fn contour_segments(xs: &[f64], ys: &[f64], values: &[Vec<f64>], level: f64) -> Vec<Segment> {
    let mut out = Vec::new();
    let value = |i: usize, j: usize| values.get(j).and_then(|row| row.get(i)).copied();
    for j in 0..ys.len().saturating_sub(1) {
        for i in 0..xs.len().saturating_sub(1) {
            // Corners counter-clockwise from (i, j): 0 = (i, j), 1 = (i+1, j), 2 = (i+1, j+1),
            // 3 = (i, j+1).
            let (Some(a), Some(b), Some(c), Some(d)) = (
                value(i, j),
                value(i + 1, j),
                value(i + 1, j + 1),
                value(i, j + 1),
            ) else {
                continue;
            };
            let v = [a, b, c, d];
            if v.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let p = [
                (xs[i], ys[j]),
                (xs[i + 1], ys[j]),
                (xs[i + 1], ys[j + 1]),
                (xs[i], ys[j + 1]),
            ];
            // The crossing on edge e, from corner e to corner e + 1.
            let cross = |e: usize| {
                let (k, l) = (e, (e + 1) % 4);
                let t = (level - v[k]) / (v[l] - v[k]);
                (
                    p[k].0 + t * (p[l].0 - p[k].0),
                    p[k].1 + t * (p[l].1 - p[k].1),
                )
            };
            let above: Vec<bool> = v.iter().map(|&x| x > level).collect();
            let crossed: Vec<usize> = (0..4).filter(|&e| above[e] != above[(e + 1) % 4]).collect();
            match crossed.len() {
                2 => out.push([cross(crossed[0]), cross(crossed[1])]),
                4 => {
                    // A saddle: corners 0 and 2 on one side, 1 and 3 on the other. If the
                    // centre is on corner 0's side, the lines cut off corners 1 and 3.
                    let centre_like_0 = (v.iter().sum::<f64>() / 4.0 > level) == above[0];
                    if centre_like_0 {
                        out.push([cross(0), cross(1)]);
                        out.push([cross(2), cross(3)]);
                    } else {
                        out.push([cross(3), cross(0)]);
                        out.push([cross(1), cross(2)]);
                    }
                }
                _ => {}
            }
        }
    }
    // A level through a grid point gives zero-length pieces there.
    out.retain(|[a, b]| a != b);
    out
}

/// `n` levels evenly spaced strictly inside the range of the finite values (none if the
/// values are all equal or there are none).
pub fn levels(values: &[Vec<f64>], n: usize) -> Vec<f64> {
    let finite = values.iter().flatten().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !(hi > lo) {
        return Vec::new();
    }
    (1..=n)
        .map(|k| lo + (hi - lo) * k as f64 / (n + 1) as f64)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(f: impl Fn(f64, f64) -> f64, n: usize) -> (Vec<f64>, Vec<f64>, Vec<Vec<f64>>) {
        let xs: Vec<f64> = (0..n)
            .map(|i| -1.0 + 2.0 * i as f64 / (n - 1) as f64)
            .collect();
        let ys = xs.clone();
        let v = ys
            .iter()
            .map(|&y| xs.iter().map(|&x| f(x, y)).collect())
            .collect();
        (xs, ys, v)
    }

    #[test]
    fn a_plane_gives_a_straight_line_at_the_level() {
        let (xs, ys, v) = sample(|x, y| 2.0 * x + 0.0 * y, 11);
        let segs = contour_segments(&xs, &ys, &v, 0.3);
        // One segment per row of cells, all on x = 0.15.
        assert_eq!(segs.len(), 10);
        for s in &segs {
            for (x, _) in s {
                assert!((x - 0.15).abs() < 1e-12, "{s:?}");
            }
        }
    }

    #[test]
    fn a_cone_gives_a_closed_circle() {
        let (xs, ys, v) = sample(|x, y| (x * x + y * y).sqrt(), 41);
        // (A level off the grid values: one through a grid point touches it from several cells.)
        let segs = contour_segments(&xs, &ys, &v, 0.51);
        assert!(segs.len() > 40);
        for s in &segs {
            for (x, y) in s {
                let r = (x * x + y * y).sqrt();
                assert!((r - 0.51).abs() < 5e-3, "{r}");
            }
        }
        // Closed: every end point is shared by exactly two segments.
        let ends: Vec<(f64, f64)> = segs.iter().flat_map(|s| s.iter().copied()).collect();
        for e in &ends {
            let n = ends
                .iter()
                .filter(|f| (f.0 - e.0).abs() < 1e-12 && (f.1 - e.1).abs() < 1e-12)
                .count();
            assert_eq!(n, 2, "open end at {e:?}");
        }
    }

    #[test]
    fn cells_with_a_missing_value_are_skipped_and_saddles_split() {
        let xs = [0.0, 1.0];
        let ys = [0.0, 1.0];
        let nan = vec![vec![0.0, f64::NAN], vec![1.0, 1.0]];
        assert!(contour_segments(&xs, &ys, &nan, 0.5).is_empty());
        let saddle = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
        let segs = contour_segments(&xs, &ys, &saddle, 0.4);
        assert_eq!(segs.len(), 2);
        let levels = levels(&saddle, 3);
        assert_eq!(levels, vec![0.25, 0.5, 0.75]);
        assert!(super::levels(&[vec![f64::NAN]], 3).is_empty());
    }
}
