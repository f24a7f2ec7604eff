//! Accuracy tests of the real-root solvers in `rt_math::roots`: the original program's
//! fixed cases, degenerate and non-finite inputs, and proptest properties over random
//! roots (simple, double, nearly equal, mixed with complex pairs). Run with
//! `--nocapture` to see the worst relative error each property met.
//!
//! # What accuracy is asked for, and why it is achievable
//!
//! Every distinct real root `r` must be found within `1e-8 * max(1, |r|)`, nothing
//! else may be returned, and the roots must be strictly ascending. The coefficients
//! are multiplied out from the roots in `f64`, so they are rounded, and a root can be
//! no more accurate than that rounding allows: it moves a simple root `r_i` by about
//! `u * prod_j (|r_i| + |r_j|) / |r_i - r_j|` (`u = 2^-53`). The generators therefore
//! keep roots that are not meant to be close apart by a minimum relative gap
//! `|x - y| / (max(1, |x|) + max(1, |y|))`; with it the bound is far below `1e-8`.
//!
//! Nearly equal roots `r`, `r + d` are resolvable only when `d` is large against
//! `sqrt(u) |r|`: below about `1e-7 |r|` the solvers' zero test (see the `roots`
//! module docs) takes them for one double root, and the coefficient rounding alone
//! moves them by `~ u r^2 / d`, which exceeds `1e-8 |r|` once `d < ~1e-8 |r|`. So `d`
//! is drawn relative to the root, `d = delta * max(1, |r|)` with `delta` in
//! `[1e-6, 1e-3]` (for `|r| <= 1` this is an absolute `d` in that range), and the
//! other roots keep a relative gap of at least 0.25 from the pair.

use std::cell::Cell;
use std::fmt::Debug;

use proptest::prelude::*;
use proptest::test_runner::{TestCaseError, TestRunner};
use rt_math::{
    Roots, solve_cubic, solve_cubic_in, solve_quadratic, solve_quartic, solve_quartic_in,
};

/// Relative tolerance: a root `x` matches `r` when `|x - r| <= TOL * max(1, |r|)`.
const TOL: f64 = 1e-8;

/// Cases per property, unless `PROPTEST_CASES` says otherwise.
const CASES: u32 = 2000;

/// The absolute tolerance for a true root `r`.
fn tolerance(r: f64) -> f64 {
    TOL * r.abs().max(1.0)
}

/// The relative error of `x` as an approximation of `r`.
fn relative_error(x: f64, r: f64) -> f64 {
    (x - r).abs() / r.abs().max(1.0)
}

/// Ascending coefficients of `lead * prod (x - r) * prod (x^2 + p x + q)`, multiplied
/// out in `f64` as a caller would.
fn expand(lead: f64, real: &[f64], complex: &[(f64, f64)]) -> Vec<f64> {
    let mut c = vec![lead];
    let mut times = |factor: &[f64]| {
        let mut out = vec![0.0; c.len() + factor.len() - 1];
        for (i, a) in c.iter().enumerate() {
            for (j, b) in factor.iter().enumerate() {
                out[i + j] += a * b;
            }
        }
        c = out;
    };
    for &r in real {
        times(&[-r, 1.0]);
    }
    for &(p, q) in complex {
        times(&[q, p, 1.0]);
    }
    c
}

/// Solves the polynomial with ascending coefficients `c` (degree 2 to 4).
fn solve(c: &[f64]) -> Roots {
    match *c {
        [c0, c1, c2] => solve_quadratic(c2, c1, c0),
        [c0, c1, c2, c3] => solve_cubic(c3, c2, c1, c0),
        [c0, c1, c2, c3, c4] => solve_quartic(c4, c3, c2, c1, c0),
        _ => panic!("degree {} is not 2 to 4", c.len() as isize - 1),
    }
}

/// Checks `found` against the true real roots `expected` (repeats allowed; each
/// distinct value must be found once). Returns the worst relative error.
fn check(found: &Roots, expected: &[f64]) -> Result<f64, String> {
    let mut distinct = expected.to_vec();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    if !found.windows(2).all(|w| w[0] < w[1]) {
        return Err(format!("not strictly ascending: {found:?}"));
    }
    let mut worst: f64 = 0.0;
    for &r in &distinct {
        let Some(error) = found
            .iter()
            .filter(|&x| (x - r).abs() <= tolerance(r))
            .map(|x| relative_error(x, r))
            .reduce(f64::min)
        else {
            return Err(format!(
                "missed root {r:e}: found {found:?}, expected {distinct:?}"
            ));
        };
        worst = worst.max(error);
    }
    for x in found {
        if !distinct.iter().any(|&r| (x - r).abs() <= tolerance(r)) {
            return Err(format!(
                "spurious root {x:e}: found {found:?}, expected {distinct:?}"
            ));
        }
    }
    if found.len() != distinct.len() {
        return Err(format!("found {found:?}, expected {distinct:?}"));
    }
    Ok(worst)
}

/// Solves `c` and checks it against `expected`, panicking with the details.
#[track_caller]
fn assert_roots(c: &[f64], expected: &[f64]) {
    let found = solve(c);
    if let Err(message) = check(&found, expected) {
        panic!("coefficients {c:?}: {message}");
    }
}

/// Runs `test` on `CASES` values of `strategy` and prints the worst relative error.
fn property<S>(name: &str, strategy: S, test: impl Fn(S::Value) -> Result<f64, String>)
where
    S: Strategy,
    S::Value: Debug,
{
    let mut config = ProptestConfig::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        config.cases = CASES;
    }
    // Regression files would land beside the sources; the failing input is printed.
    config.failure_persistence = None;
    let cases = config.cases;
    let worst = Cell::new(0.0f64);
    let mut runner = TestRunner::new(config);
    let result = runner.run(&strategy, |value| {
        let error = test(value).map_err(TestCaseError::fail)?;
        worst.set(worst.get().max(error));
        Ok(())
    });
    if let Err(failure) = result {
        panic!("{name}: {failure}");
    }
    println!(
        "{name}: {cases} cases, worst relative error {:.2e}",
        worst.get()
    );
}

/// A leading coefficient: magnitude in `[0.1, 10]`, either sign.
fn lead() -> impl Strategy<Value = f64> {
    (0.1f64..=10.0, any::<bool>()).prop_map(|(m, negative)| if negative { -m } else { m })
}

/// A root in `[-100, 100]`.
fn root() -> impl Strategy<Value = f64> {
    -100.0f64..=100.0
}

/// `n` values in `[0, 1)`, to be placed by [`place`].
fn units(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(0.0f64..1.0, n)
}

/// The relative gap between `x` and `y`.
fn gap(x: f64, y: f64) -> f64 {
    (x - y).abs() / (x.abs().max(1.0) + y.abs().max(1.0))
}

/// A root in `[-100, 100]` chosen by `t` in `[0, 1)` at a relative gap of at least
/// `min_gap` from every root in `avoid`: the first of the points `t`, `t + phi`,
/// `t + 2 phi`, ... (mod 1, `phi` the golden ratio's fraction) mapped to `[-100, 100]`
/// that keeps the gap. Deterministic, so proptest can shrink `t`.
fn place(t: f64, avoid: &[f64], min_gap: f64) -> f64 {
    let mut t = t;
    for _ in 0..1000 {
        let x = -100.0 + 200.0 * t;
        if avoid.iter().all(|&r| gap(x, r) >= min_gap) {
            return x;
        }
        t = (t + 0.618_033_988_749_895) % 1.0;
    }
    panic!("no room for a root {min_gap} away from {avoid:?}");
}

/// Places `units` one after another, each at `min_gap` from `avoid` and the earlier
/// ones, and returns `avoid` followed by the placed roots.
fn place_all(avoid: &[f64], units: &[f64], min_gap: f64) -> Vec<f64> {
    let mut roots = avoid.to_vec();
    for &t in units {
        let x = place(t, &roots, min_gap);
        roots.push(x);
    }
    roots
}

/// `(p, q)` of `x^2 + p x + q` with the complex roots `m +- i w`, `w = w_rel *
/// max(1, |m|)`: `p^2 - 4q = -4 w^2 < 0` with a margin relative to the roots' size.
fn complex_pair(m: f64, w_rel: f64) -> (f64, f64) {
    let w = w_rel * m.abs().max(1.0);
    (-2.0 * m, m * m + w * w)
}

/// `delta` log-uniform in `[1e-6, 1e-3]`.
fn delta() -> impl Strategy<Value = f64> {
    (-6.0f64..=-3.0).prop_map(|e| 10f64.powf(e))
}

// ---------------------------------------------------------------------------------
// The original program's cases.

#[test]
fn quartic_with_roots_2_3_4_5() {
    assert_roots(&[120.0, -154.0, 71.0, -14.0, 1.0], &[2.0, 3.0, 4.0, 5.0]);
}

#[test]
fn quartic_with_roots_3_2_minus_2_5_53_minus_8_7() {
    let roots = [3.2, -2.5, 53.0, -8.7];
    assert_roots(&expand(1.0, &roots, &[]), &roots);
}

#[test]
fn cubic_with_roots_2_3_4() {
    assert_roots(&[-24.0, 26.0, -9.0, 1.0], &[2.0, 3.0, 4.0]);
}

#[test]
fn quartic_of_two_complex_pairs_has_no_real_root() {
    // Roots 3.2 +- 4.1i and -2.5 +- 7.7i.
    let c = expand(
        1.0,
        &[],
        &[(-6.4, 3.2 * 3.2 + 4.1 * 4.1), (5.0, 2.5 * 2.5 + 7.7 * 7.7)],
    );
    assert_roots(&c, &[]);
}

#[test]
fn quartic_with_two_real_and_two_complex_roots_returns_the_two_real() {
    let c = expand(1.0, &[-2.0, 1.0], &[(-6.4, 3.2 * 3.2 + 4.1 * 4.1)]);
    assert_roots(&c, &[-2.0, 1.0]);
}

#[test]
fn quadratic_with_complex_roots_has_none() {
    assert_eq!(solve_quadratic(1.0, 0.0, 1.0), Roots::EMPTY);
    assert_eq!(solve_quadratic(1.0, 2.0, 5.0), Roots::EMPTY);
    assert_eq!(solve_quadratic(-3.0, 1.0, -1.0), Roots::EMPTY);
}

// ---------------------------------------------------------------------------------
// Multiple roots: returned once, at the touching point.

#[test]
fn tangent_roots_are_returned_once() {
    assert_eq!(solve_quadratic(1.0, -6.0, 9.0).as_slice(), &[3.0]);
    assert_roots(&expand(2.0, &[1.0, 1.0, -2.0], &[]), &[-2.0, 1.0]);
    assert_roots(&expand(-0.5, &[1.0, 1.0, 2.0, 2.0], &[]), &[1.0, 2.0]);
    assert_roots(&expand(1.0, &[0.3, 0.3], &[(1.0, 5.0)]), &[0.3]);
}

#[test]
fn triple_and_quadruple_roots_are_returned_once() {
    assert_eq!(solve_cubic(1.0, -6.0, 12.0, -8.0).as_slice(), &[2.0]);
    assert_eq!(solve_quartic(1.0, -4.0, 6.0, -4.0, 1.0).as_slice(), &[1.0]);
    assert_roots(&expand(1.0, &[-1.5, -1.5, -1.5, 4.0], &[]), &[-1.5, 4.0]);
}

#[test]
fn roots_at_zero() {
    assert_eq!(solve_quadratic(2.0, 0.0, 0.0).as_slice(), &[0.0]);
    assert_eq!(solve_cubic(1.0, 0.0, 0.0, 0.0).as_slice(), &[0.0]);
    assert_eq!(
        solve_quartic(1.0, 0.0, -1.0, 0.0, 0.0).as_slice(),
        &[-1.0, 0.0, 1.0]
    );
    assert_roots(&[0.0, -6.0, 11.0, -6.0, 1.0], &[0.0, 1.0, 2.0, 3.0]);
}

// ---------------------------------------------------------------------------------
// Degenerate and extreme coefficients.

#[test]
fn zero_leading_coefficients_fall_back_to_lower_degree() {
    let cubic_123 = [-6.0, 11.0, -6.0, 1.0];
    assert_eq!(solve_quartic(0.0, 1.0, -6.0, 11.0, -6.0), solve(&cubic_123));
    assert_roots(&[2.0, -3.0, 1.0, 0.0, 0.0], &[1.0, 2.0]);
    assert_eq!(solve_quartic(0.0, 0.0, 0.0, 2.0, -4.0).as_slice(), &[2.0]);
    assert_eq!(solve_quartic(0.0, 0.0, 0.0, 0.0, 3.0), Roots::EMPTY);
    assert_eq!(solve_cubic(0.0, 1.0, -3.0, 2.0).as_slice(), &[1.0, 2.0]);
    assert_eq!(solve_cubic(0.0, 0.0, 4.0, 2.0).as_slice(), &[-0.5]);
    assert_eq!(solve_cubic(0.0, 0.0, 0.0, 1.0), Roots::EMPTY);
    assert_eq!(solve_quadratic(0.0, 2.0, -4.0).as_slice(), &[2.0]);
    assert_eq!(solve_quadratic(0.0, 0.0, 5.0), Roots::EMPTY);
}

#[test]
fn all_zero_coefficients_give_no_roots() {
    assert_eq!(solve_quadratic(0.0, 0.0, 0.0), Roots::EMPTY);
    assert_eq!(solve_cubic(0.0, 0.0, 0.0, 0.0), Roots::EMPTY);
    assert_eq!(solve_quartic(0.0, 0.0, 0.0, 0.0, 0.0), Roots::EMPTY);
    assert_eq!(solve_quartic(-0.0, 0.0, -0.0, 0.0, -0.0), Roots::EMPTY);
}

#[test]
fn negligible_leading_coefficient_drops_the_degree() {
    // 1e-20 x^2 is below the rounding of x + 1 wherever x + 1 has its root.
    assert_eq!(solve_quadratic(1e-20, 1.0, 1.0).as_slice(), &[-1.0]);
    assert_eq!(solve_cubic(1e-30, 1.0, -3.0, 2.0).as_slice(), &[1.0, 2.0]);
    assert_roots(&[-6.0, 11.0, -6.0, 1.0, 1e-25], &[1.0, 2.0, 3.0]);
    // 1e-10 x^2 is not negligible: both roots, -1e10 + 1 and -1 - 1e-10 (to 1e-20).
    let r = solve_quadratic(1e-10, 1.0, 1.0);
    assert_eq!(r.len(), 2);
    assert!(relative_error(r[0], -1e10 + 1.0) < 1e-14, "{r:?}");
    assert!(relative_error(r[1], -1.0 - 1e-10) < 1e-14, "{r:?}");
}

#[test]
fn the_degree_rule_is_scale_invariant() {
    // Roots near 1e4: e = 1e16 dwarfs a = 1, yet every root is kept.
    let roots = [1e4, 2e4, -3e4, 5e3];
    assert_roots(&expand(1.0, &roots, &[]), &roots);
    let tiny = [1e-4, 2e-4, -3e-4, 5e-5];
    let found = solve(&expand(1.0, &tiny, &[]));
    assert_eq!(found.len(), 4, "{found:?}");
    for (x, r) in found.iter().zip([-3e-4, 5e-5, 1e-4, 2e-4]) {
        assert!((x - r).abs() <= 1e-12 * r.abs(), "{found:?}");
    }
}

#[test]
fn huge_and_tiny_coefficients() {
    for scale in [1e300, 1e-300, -1e200, 1e-310] {
        assert_roots(&expand(scale, &[1.0, 2.0], &[]), &[1.0, 2.0]);
        assert_roots(&expand(scale, &[1.0, 2.0, 3.0], &[]), &[1.0, 2.0, 3.0]);
        assert_roots(
            &expand(scale, &[1.0, 2.0, 3.0, 4.0], &[]),
            &[1.0, 2.0, 3.0, 4.0],
        );
    }
    assert_roots(&expand(1.0, &[1e30, -1e30], &[]), &[-1e30, 1e30]);
}

#[test]
fn non_finite_coefficients_give_no_roots() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for i in 0..5 {
            let mut c = [1.0, -10.0, 35.0, -50.0, 24.0];
            c[i] = bad;
            assert_eq!(solve_quartic(c[0], c[1], c[2], c[3], c[4]), Roots::EMPTY);
            if i < 4 {
                assert_eq!(solve_cubic(c[0], c[1], c[2], c[3]), Roots::EMPTY);
            }
            if i < 3 {
                assert_eq!(solve_quadratic(c[0], c[1], c[2]), Roots::EMPTY);
            }
        }
    }
}

#[test]
fn arbitrary_coefficients_never_panic_and_give_sorted_finite_roots() {
    let coefficient = prop_oneof![
        4 => prop::num::f64::ANY,
        4 => -1e3f64..1e3,
        1 => Just(0.0),
    ];
    property(
        "arbitrary coefficients",
        prop::array::uniform5(coefficient),
        |c| {
            for (degree, roots) in [
                (2, solve_quadratic(c[0], c[1], c[2])),
                (3, solve_cubic(c[0], c[1], c[2], c[3])),
                (4, solve_quartic(c[0], c[1], c[2], c[3], c[4])),
            ] {
                if roots.len() > degree
                    || !roots.iter().all(f64::is_finite)
                    || !roots.windows(2).all(|w| w[0] < w[1])
                {
                    return Err(format!("degree {degree}: {roots:?}"));
                }
            }
            Ok(0.0)
        },
    );
}

// ---------------------------------------------------------------------------------
// Properties over random roots in [-100, 100], leading coefficient +-[0.1, 10].

/// Distinct simple roots: pairwise relative gap at least 0.005.
fn simple_roots(degree: usize) {
    property(
        &format!("simple roots, degree {degree}"),
        (lead(), root(), units(degree - 1)),
        |(lead, first, units)| {
            let roots = place_all(&[first], &units, 0.005);
            check(&solve(&expand(lead, &roots, &[])), &roots)
        },
    );
}

#[test]
fn simple_roots_of_quadratics() {
    simple_roots(2);
}

#[test]
fn simple_roots_of_cubics() {
    simple_roots(3);
}

#[test]
fn simple_roots_of_quartics() {
    simple_roots(4);
}

/// A double root `r` and simple roots at a relative gap of at least 0.05 from it and
/// from each other. The double root must come back once, within the tolerance.
fn double_root(degree: usize) {
    property(
        &format!("double root, degree {degree}"),
        (lead(), root(), units(degree - 2)),
        |(lead, r, units)| {
            let mut roots = place_all(&[r], &units, 0.05);
            roots.push(r);
            check(&solve(&expand(lead, &roots, &[])), &roots)
        },
    );
}

#[test]
fn double_root_of_quadratics() {
    double_root(2);
}

#[test]
fn double_root_of_cubics() {
    double_root(3);
}

#[test]
fn double_root_of_quartics() {
    double_root(4);
}

#[test]
fn two_double_roots_of_quartics() {
    property(
        "two double roots, degree 4",
        (lead(), root(), 0.0f64..1.0),
        |(lead, r, t)| {
            let s = place(t, &[r], 0.05);
            check(&solve(&expand(lead, &[r, r, s, s], &[])), &[r, s])
        },
    );
}

/// Roots `r` and `r + delta * max(1, |r|)`, both to be found; other roots at a
/// relative gap of at least 0.25 from the pair and 0.005 from each other.
fn nearly_equal_roots(degree: usize) {
    property(
        &format!("nearly equal roots, degree {degree}"),
        (lead(), root(), delta(), units(degree - 2)),
        |(lead, r, delta, units)| {
            let s = r + delta * r.abs().max(1.0);
            let mut others = Vec::new();
            for t in units {
                let mut t = t;
                let x = loop {
                    let x = place(t, &[r, s], 0.25);
                    if others.iter().all(|&y| gap(x, y) >= 0.005) {
                        break x;
                    }
                    t = (t + 0.381_966_011_250_105) % 1.0;
                };
                others.push(x);
            }
            let mut roots = vec![r, s];
            roots.extend(others);
            check(&solve(&expand(lead, &roots, &[])), &roots)
        },
    );
}

#[test]
fn nearly_equal_roots_of_quadratics() {
    nearly_equal_roots(2);
}

#[test]
fn nearly_equal_roots_of_cubics() {
    nearly_equal_roots(3);
}

#[test]
fn nearly_equal_roots_of_quartics() {
    nearly_equal_roots(4);
}

// ---------------------------------------------------------------------------------
// Real roots mixed with complex pairs m +- i w, w = w_rel * max(1, |m|).

#[test]
fn complex_pair_of_quadratics() {
    property(
        "complex pair, degree 2",
        (lead(), root(), 0.1f64..=2.0),
        |(lead, m, w_rel)| check(&solve(&expand(lead, &[], &[complex_pair(m, w_rel)])), &[]),
    );
}

#[test]
fn cubic_with_one_real_root_and_a_complex_pair() {
    property(
        "one real root and a complex pair, degree 3",
        (lead(), root(), root(), 0.1f64..=2.0),
        |(lead, r, m, w_rel)| check(&solve(&expand(lead, &[r], &[complex_pair(m, w_rel)])), &[r]),
    );
}

#[test]
fn quartic_with_two_real_roots_and_a_complex_pair() {
    property(
        "two real roots and a complex pair, degree 4",
        (lead(), root(), 0.0f64..1.0, root(), 0.1f64..=2.0),
        |(lead, r, t, m, w_rel)| {
            let roots = place_all(&[r], &[t], 0.005);
            check(
                &solve(&expand(lead, &roots, &[complex_pair(m, w_rel)])),
                &roots,
            )
        },
    );
}

#[test]
fn quartic_with_a_double_root_and_a_complex_pair() {
    property(
        "double root and a complex pair, degree 4",
        (lead(), root(), root(), 0.1f64..=2.0),
        |(lead, r, m, w_rel)| {
            check(
                &solve(&expand(lead, &[r, r], &[complex_pair(m, w_rel)])),
                &[r],
            )
        },
    );
}

#[test]
fn quartic_with_nearly_equal_roots_and_a_complex_pair() {
    // The pair's critical value shrinks as the complex roots come near it, so they
    // keep w >= 0.5 max(1, |m|) here.
    property(
        "nearly equal roots and a complex pair, degree 4",
        (lead(), root(), delta(), root(), 0.5f64..=2.0),
        |(lead, r, delta, m, w_rel)| {
            let roots = [r, r + delta * r.abs().max(1.0)];
            check(
                &solve(&expand(lead, &roots, &[complex_pair(m, w_rel)])),
                &roots,
            )
        },
    );
}

#[test]
fn quartic_of_two_complex_pairs() {
    property(
        "two complex pairs, degree 4",
        (lead(), root(), 0.1f64..=2.0, root(), 0.1f64..=2.0),
        |(lead, m1, w1, m2, w2)| {
            let pairs = [complex_pair(m1, w1), complex_pair(m2, w2)];
            check(&solve(&expand(lead, &[], &pairs)), &[])
        },
    );
}

// ---------------------------------------------------------------------------------
// Windows: the roots in `[lo, hi]` only.

/// Solves the cubic or quartic `c` in `[lo, hi]`.
fn solve_in(c: &[f64], lo: f64, hi: f64) -> Roots {
    match *c {
        [c0, c1, c2, c3] => solve_cubic_in(c3, c2, c1, c0, lo, hi),
        [c0, c1, c2, c3, c4] => solve_quartic_in(c4, c3, c2, c1, c0, lo, hi),
        _ => panic!("degree {} is not 3 or 4", c.len() as isize - 1),
    }
}

/// A window's end chosen by `t`: anywhere in `[-120, 120]` at a relative gap of at
/// least 1e-6 from every root (a root at an end is a question of rounding).
fn window_end(t: f64, roots: &[f64]) -> f64 {
    let x = -120.0 + 240.0 * t;
    if roots.iter().all(|&r| gap(x, r) >= 1e-6) {
        x
    } else {
        x + 1e-3 * x.abs().max(1.0)
    }
}

/// Simple roots (some double), with or without a complex pair, in random windows:
/// exactly the true roots inside the window are found, to the usual accuracy.
fn roots_in_windows(degree: usize) {
    let strategy = (
        lead(),
        units(degree),
        any::<bool>(),
        0.0f64..1.0,
        0.0f64..1.0,
        0.0f64..1.0,
    );
    property(
        &format!("windowed roots of degree {degree}"),
        strategy,
        |(lead, units, double, p, a, b)| {
            let mut roots = place_all(&[], &units, 1e-3);
            if double {
                // The first root twice: a tangent, found at a critical point.
                roots[1] = roots[0];
            }
            let (real, complex) = if degree == 4 && p < 0.3 {
                // Two real roots and a complex pair.
                (&roots[..2], vec![complex_pair(200.0 * p - 30.0, 0.5)])
            } else {
                (&roots[..], Vec::new())
            };
            let c = expand(lead, real, &complex);
            let (lo, hi) = {
                let (x, y) = (window_end(a, real), window_end(b, real));
                (x.min(y), x.max(y))
            };
            let inside: Vec<f64> = real
                .iter()
                .copied()
                .filter(|r| (lo..=hi).contains(r))
                .collect();
            let found = solve_in(&c, lo, hi);
            if found.iter().any(|x| !(lo..=hi).contains(&x)) {
                return Err(format!("{found:?} outside [{lo}, {hi}]"));
            }
            check(&found, &inside).map_err(|e| format!("window [{lo}, {hi}], {c:?}: {e}"))
        },
    );
}

#[test]
fn windowed_roots_of_cubics() {
    roots_in_windows(3);
}

#[test]
fn windowed_roots_of_quartics() {
    roots_in_windows(4);
}

#[test]
fn windows_agree_with_the_whole_line() {
    // (x - 1)^2 (x - 3) (x + 2): the double root inside, the others in or out.
    let c = expand(1.0, &[1.0, 1.0, 3.0, -2.0], &[]);
    let whole = solve(&c);
    assert_eq!(whole.len(), 3);
    let w = solve_in(&c, 0.0, 2.0);
    assert_eq!(w.len(), 1);
    assert!((w[0] - 1.0).abs() < 1e-7, "{w:?}");
    let w = solve_in(&c, -5.0, 5.0);
    assert_eq!(w.len(), 3);
    for (x, y) in w.iter().zip(whole.iter()) {
        assert!((x - y).abs() < 1e-12, "{w:?} vs {whole:?}");
    }
    // Exactly at the ends: found because p vanishes there exactly.
    let w = solve_in(&c, -2.0, 3.0);
    assert_eq!(w.len(), 3, "{w:?}");
    // Empty, reversed, NaN and infinite windows; non-finite coefficients.
    assert!(solve_in(&c, 1.5, 2.5).is_empty());
    assert!(solve_in(&c, 2.0, 0.0).is_empty());
    assert!(solve_in(&c, f64::NAN, 2.0).is_empty());
    assert_eq!(solve_in(&c, f64::NEG_INFINITY, f64::INFINITY).len(), 3);
    assert!(solve_quartic_in(1.0, f64::NAN, 0.0, 0.0, -1.0, -2.0, 2.0).is_empty());
    // A degree drop takes the general path and still keeps the window.
    let w = solve_quartic_in(0.0, 1.0, -6.0, 11.0, -6.0, 1.5, 3.5);
    assert_eq!(w.len(), 2, "{w:?}");
}
