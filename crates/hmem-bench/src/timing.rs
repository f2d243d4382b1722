//! Wall-clock timing: the median of repeated runs in one session.

use std::time::{Duration, Instant};

/// How long to keep repeating a measurement.
#[derive(Clone, Copy, Debug)]
pub struct Budget {
    /// Stop repeating once the runs together took this long...
    pub total: Duration,
    /// ...but run at least this often (unless one run exceeds `single`)...
    pub min_repeats: usize,
    /// ...and at most this often.
    pub max_repeats: usize,
    /// A first run longer than this is not repeated (recorded with 1 repeat).
    pub single: Duration,
}

/// A timed result.
#[derive(Clone, Copy, Debug)]
pub struct Timed<T> {
    pub value: T,
    pub seconds: f64,
    pub repeats: usize,
}

/// Runs `f` repeatedly within `budget` and returns the last value with the median time.
/// Every run is timed, the first included: the solvers keep no state between runs, so the
/// first differs only by cold caches.
pub fn measure<T>(budget: Budget, mut f: impl FnMut() -> T) -> Timed<T> {
    let mut times = Vec::new();
    let mut spent = Duration::ZERO;
    let mut value;
    loop {
        let start = Instant::now();
        value = f();
        let elapsed = start.elapsed();
        times.push(elapsed.as_secs_f64());
        spent += elapsed;
        let n = times.len();
        let long_single = n == 1 && elapsed > budget.single;
        if long_single
            || n >= budget.max_repeats
            || (n >= budget.min_repeats && spent >= budget.total)
        {
            break;
        }
    }
    Timed {
        value,
        seconds: median(&mut times),
        repeats: times.len(),
    }
}

/// The median (mean of the two middle values for an even count).
pub fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(&mut []).is_nan());
    }

    #[test]
    fn repeats_follow_the_budget() {
        let budget = Budget {
            total: Duration::ZERO,
            min_repeats: 3,
            max_repeats: 5,
            single: Duration::from_secs(10),
        };
        let mut calls = 0;
        let t = measure(budget, || calls += 1);
        assert_eq!((t.repeats, calls), (3, 3));
        let slow = Budget {
            single: Duration::ZERO,
            ..budget
        };
        assert_eq!(measure(slow, || ()).repeats, 1);
    }
}
