//! Near-field resistance scalars (`oobleck::lubrication::NearFieldCoefficients`) against the
//! exact two-sphere resistance scalars tabulated by A. K. Townsend, Phys. Fluids 35, 127126 (2023)
//! (file `data/reference/two_sphere_resistance_scalars.txt`, copied from the MIT-licensed
//! repository Pecnut/stokesian-dynamics; provenance in `data/reference/README.md`).
//!
//! Table columns: `s' lambda gamma XA YA YB XC YC XG YG YH XM YM ZM`, `xi = s' - 2`,
//! `gamma = 0` for the 11 functions and `1` for the 12 functions, all normalised by powers of `a1`
//! (A by 6 pi a1, B and G by 4 pi a1^2, C and H by 8 pi a1^3, M by (20/3) pi a1^3).
//!
//! # Tolerances
//!
//! Our functions keep the `1/xi` and `ln(1/xi)` terms. The exact function is
//! `ours + c0 + g3 xi ln(1/xi) + O(xi)`, so the difference `d(xi) = exact - ours` tends to the
//! constant `c0`, and between two gaps `xi_a`, `xi_b` it changes by
//! `g3 [xi_a ln(1/xi_a) - xi_b ln(1/xi_b)]` (for `xi <= 0.02` the table is itself the near-field
//! form `singular + log + O(1) + g3 xi ln(1/xi)`, so this is the whole change). We therefore allow
//!
//! ```text
//! |d(xi_a) - d(xi_b)| <= TRUNCATION_MARGIN * |g3| * |xi_a ln(1/xi_a) - xi_b ln(1/xi_b)|
//!                        + ROUNDING * (|exact(xi_a)| + |exact(xi_b)|)
//! ```
//!
//! with `g3` the published coefficient of the `xi ln(1/xi)` term (Jeffrey & Onishi 1984,
//! Jeffrey 1992, as corrected and rescaled by Townsend 2023; transcribed below, used ONLY for the
//! tolerance) and `ROUNDING = 5e-9` the half-unit of the 9th significant digit printed in the
//! table. A wrong `1/xi` coefficient `delta` changes `d` by `delta (1/xi_a - 1/xi_b)` (~ 9e4 delta
//! between 1e-5 and 1e-4), a wrong log coefficient `delta` by `delta ln 10 = 2.3 delta`; both are
//! far above the tolerance unless `delta` is tiny (see `squeeze_only_fails_the_convergence_test`).

use nalgebra::{DMatrix, DVector};
use oobleck::lubrication::{Lubrication, NearFieldCoefficients, PairScalars, RADIUS_POWER_A, RADIUS_POWER_BG, RADIUS_POWER_CHM};

/// Path of the reference table (repository copy, so that CI on a fresh clone has it).
const REFERENCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/reference/two_sphere_resistance_scalars.txt");

/// Size ratios tabulated in the reference file.
const LAMBDAS: [f64; 5] = [0.01, 0.1, 1.0, 10.0, 100.0];

/// Relative half-unit of the 9th significant digit (values printed as `d.dddddddde+XX`).
const ROUNDING: f64 = 5e-9;

/// Safety factor on the `g3 xi ln(1/xi)` truncation estimate (the measured drifts equal the
/// estimate to within the rounding term; 5 % leaves room for the printed-digit rounding of `xi`).
const TRUNCATION_MARGIN: f64 = 1.05;

/// The three gaps of the convergence test (all present in the table: s' = 2.00001, 2.0001, 2.001).
const XI_CONVERGENCE: [f64; 3] = [1e-5, 1e-4, 1e-3];

/// Largest gap of the near-field rows of the table (`s' <= 2.02` are near-field forms; README).
const XI_NEAR_FIELD_MAX: f64 = 0.02;

// ------------------------------------------------------------------------------------------------
// The reference table
// ------------------------------------------------------------------------------------------------

/// One row: `s'`, `lambda`, `gamma`, then the 11 scalar columns.
#[derive(Clone, Copy, Debug)]
struct Row {
    s: f64,
    lambda: f64,
    gamma: u8,
    v: [f64; 11],
}

/// Column indices (after `s' lambda gamma`) in the reference table.
const XA: usize = 0;
const YA: usize = 1;
const YB: usize = 2;
const XC: usize = 3;
const YC: usize = 4;
const XG: usize = 5;
const YG: usize = 6;
const YH: usize = 7;
const XM: usize = 8;
const YM: usize = 9;
const ZM: usize = 10;

fn load_table() -> Vec<Row> {
    let text = std::fs::read_to_string(REFERENCE).unwrap_or_else(|e| panic!("cannot read reference table {REFERENCE}: {e}"));
    let mut rows = Vec::new();
    for line in text.lines().skip(2) {
        let nums: Vec<f64> =
            line.split_whitespace().map(|t| t.parse::<f64>().unwrap_or_else(|e| panic!("bad number {t:?}: {e}"))).collect();
        if nums.is_empty() {
            continue;
        }
        assert_eq!(nums.len(), 14, "row with {} columns: {line}", nums.len());
        let mut v = [0.0; 11];
        v.copy_from_slice(&nums[3..]);
        rows.push(Row { s: nums[0], lambda: nums[1], gamma: nums[2] as u8, v });
    }
    // 5 lambdas x 38 gaps x (11, 12).
    assert_eq!(rows.len(), 380, "unexpected number of rows in {REFERENCE}");
    rows
}

fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

/// Tabulated value of column `col` for size ratio `lambda`, function `gamma` (0: 11, 1: 12), gap `xi`.
fn exact(table: &[Row], lambda: f64, gamma: u8, col: usize, xi: f64) -> f64 {
    table
        .iter()
        .find(|r| same(r.lambda, lambda) && r.gamma == gamma && (r.s - 2.0 - xi).abs() < 1e-9 * xi.max(1e-3))
        .unwrap_or_else(|| panic!("no row lambda={lambda} gamma={gamma} xi={xi}"))
        .v[col]
}

// ------------------------------------------------------------------------------------------------
// The functions under test, and their truncation coefficients g3 (tolerance only)
// ------------------------------------------------------------------------------------------------

/// Reads one field of `PairScalars`.
type Getter = fn(&PairScalars) -> f64;

/// A singular (1/xi or log) scalar function: its table column, its fields in `PairScalars`, and
/// the coefficient of its `xi ln(1/xi)` term in the 11 and 12 functions (a1-normalisation).
#[derive(Clone, Copy)]
struct Func {
    name: &'static str,
    col: usize,
    f11: Getter,
    f12: Getter,
    g3_11: fn(f64) -> f64,
    g3_12: fn(f64) -> f64,
}

impl Func {
    fn field(&self, p: &PairScalars, gamma: u8) -> f64 {
        if gamma == 0 {
            (self.f11)(p)
        } else {
            (self.f12)(p)
        }
    }
    fn g3(&self, lambda: f64, gamma: u8) -> f64 {
        if gamma == 0 {
            (self.g3_11)(lambda)
        } else {
            (self.g3_12)(lambda)
        }
    }
}

fn p3(l: f64) -> f64 {
    (1.0 + l).powi(3)
}
fn p2(l: f64) -> f64 {
    (1.0 + l).powi(2)
}

// Coefficients of xi ln(1/xi), in a1-normalisation. Sources: J&O 1984 (X^A, Y^A, Y^B, Y^C: the
// "g3" of secs. 3, 4, 5, 7 and the "g5" of Y^C_12), Jeffrey 1992 eqs. 19b, 27b, 35b, 48b, 64b
// (X^G, Y^G, Y^H, X^M, Y^M), as corrected/rescaled by Townsend 2023 (Townsend's reference script
// functions G3xa, G3ya, G3yb, G3yc, G5yc, G3xg, G3yg, G3yh, G6yh, G3xm, G6xm, G3ym, G6ym).
// Only their absolute values enter the tolerance, so the sign convention of the 12 forms is moot.
fn g3_xa(l: f64) -> f64 {
    (1.0 + 18.0 * l - 29.0 * l * l + 18.0 * l.powi(3) + l.powi(4)) / (42.0 * p3(l))
}
fn g3_ya(l: f64) -> f64 {
    2.0 * (16.0 - 45.0 * l + 58.0 * l * l - 45.0 * l.powi(3) + 16.0 * l.powi(4)) / (375.0 * p3(l))
}
fn g3_yb(l: f64) -> f64 {
    -(32.0 - 33.0 * l + 83.0 * l * l + 43.0 * l.powi(3)) / (250.0 * p2(l))
}
fn g3_yc11(l: f64) -> f64 {
    (8.0 + 6.0 * l + 33.0 * l * l) / (125.0 * (1.0 + l))
}
fn g3_yc12(l: f64) -> f64 {
    l * (43.0 - 24.0 * l + 43.0 * l * l) / (500.0 * (1.0 + l))
}
fn g3_xg(l: f64) -> f64 {
    (5.0 + 181.0 * l - 453.0 * l * l + 566.0 * l.powi(3) - 65.0 * l.powi(4)) / (140.0 * p3(l))
}
fn g3_yg(l: f64) -> f64 {
    (32.0 - 179.0 * l + 532.0 * l * l - 356.0 * l.powi(3) + 221.0 * l.powi(4)) / (500.0 * p3(l))
}
fn g3_yh11(l: f64) -> f64 {
    (16.0 - 61.0 * l + 180.0 * l * l + 2.0 * l.powi(3)) / (500.0 * p2(l))
}
fn g3_yh12(l: f64) -> f64 {
    (43.0 * l + 147.0 * l * l - 185.0 * l.powi(3) + 221.0 * l.powi(4)) / (1000.0 * p2(l))
}
fn g3_xm11(l: f64) -> f64 {
    (5.0 + 272.0 * l - 831.0 * l * l + 1322.0 * l.powi(3) - 415.0 * l.powi(4)) / (350.0 * p3(l))
}
fn g3_xm12(l: f64) -> f64 {
    (-65.0 * l + 832.0 * l * l - 1041.0 * l.powi(3) + 832.0 * l.powi(4) - 65.0 * l.powi(5)) / (350.0 * p3(l))
}
fn g3_ym11(l: f64) -> f64 {
    (24.0 - 201.0 * l + 882.0 * l * l - 1182.0 * l.powi(3) + 591.0 * l.powi(4)) / (625.0 * p3(l))
}
fn g3_ym12(l: f64) -> f64 {
    3.0 * l * (221.0 - 728.0 * l + 1902.0 * l * l - 728.0 * l.powi(3) + 221.0 * l.powi(4)) / (2500.0 * p3(l))
}

const FUNCS: [Func; 9] = [
    Func { name: "XA", col: XA, f11: |p| p.xa11, f12: |p| p.xa12, g3_11: g3_xa, g3_12: g3_xa },
    Func { name: "YA", col: YA, f11: |p| p.ya11, f12: |p| p.ya12, g3_11: g3_ya, g3_12: g3_ya },
    Func { name: "YB", col: YB, f11: |p| p.yb11, f12: |p| p.yb12, g3_11: g3_yb, g3_12: g3_yb },
    Func { name: "YC", col: YC, f11: |p| p.yc11, f12: |p| p.yc12, g3_11: g3_yc11, g3_12: g3_yc12 },
    Func { name: "XG", col: XG, f11: |p| p.xg11, f12: |p| p.xg12, g3_11: g3_xg, g3_12: g3_xg },
    Func { name: "YG", col: YG, f11: |p| p.yg11, f12: |p| p.yg12, g3_11: g3_yg, g3_12: g3_yg },
    Func { name: "YH", col: YH, f11: |p| p.yh11, f12: |p| p.yh12, g3_11: g3_yh11, g3_12: g3_yh12 },
    Func { name: "XM", col: XM, f11: |p| p.xm11, f12: |p| p.xm12, g3_11: g3_xm11, g3_12: g3_xm12 },
    Func { name: "YM", col: YM, f11: |p| p.ym11, f12: |p| p.ym12, g3_11: g3_ym11, g3_12: g3_ym12 },
];

fn func(name: &str) -> Func {
    *FUNCS.iter().find(|f| f.name == name).unwrap()
}

fn xlnx(xi: f64) -> f64 {
    xi * (1.0 / xi).ln()
}

// ------------------------------------------------------------------------------------------------
// Linear combinations of functions (a single function is a one-term combination)
// ------------------------------------------------------------------------------------------------

/// `coef * f_gamma(lambda_eval)` for one function.
#[derive(Clone, Copy)]
struct Term {
    coef: f64,
    lambda_eval: f64,
    gamma: u8,
    f: Func,
}

fn term(coef: f64, lambda_eval: f64, gamma: u8, name: &str) -> Term {
    Term { coef, lambda_eval, gamma, f: func(name) }
}

/// `sum coef * exact` from the table.
fn combo_exact(table: &[Row], terms: &[Term], xi: f64) -> f64 {
    terms.iter().map(|t| t.coef * exact(table, t.lambda_eval, t.gamma, t.f.col, xi)).sum()
}

/// `sum |coef * exact|` (scale of the rounding error).
fn combo_exact_abs(table: &[Row], terms: &[Term], xi: f64) -> f64 {
    terms.iter().map(|t| (t.coef * exact(table, t.lambda_eval, t.gamma, t.f.col, xi)).abs()).sum()
}

/// `sum coef * ours(level)`.
fn combo_ours(terms: &[Term], xi: f64, level: Lubrication) -> f64 {
    terms.iter().map(|t| t.coef * t.f.field(&NearFieldCoefficients::new(t.lambda_eval).evaluate(xi, level), t.gamma)).sum()
}

/// `sum |coef g3|`: bound on the `xi ln(1/xi)` coefficient of the combination.
fn combo_g3(terms: &[Term]) -> f64 {
    terms.iter().map(|t| (t.coef * t.f.g3(t.lambda_eval, t.gamma)).abs()).sum()
}

/// The convergence check: `d(xi) = exact - ours(level)` for the combination (or `d = exact` if
/// `level` is `None`: for relations whose exact combination must itself be O(1)); returns, for the
/// two successive gap pairs of `XI_CONVERGENCE`, (measured |d(a) - d(b)|, tolerance).
fn drifts(table: &[Row], terms: &[Term], level: Option<Lubrication>) -> [(f64, f64); 2] {
    let d = |xi: f64| combo_exact(table, terms, xi) - level.map_or(0.0, |lv| combo_ours(terms, xi, lv));
    let g3 = combo_g3(terms);
    let pair = |a: f64, b: f64| {
        let measured = (d(a) - d(b)).abs();
        let tol = TRUNCATION_MARGIN * g3 * (xlnx(a) - xlnx(b)).abs()
            + ROUNDING * (combo_exact_abs(table, terms, a) + combo_exact_abs(table, terms, b))
            + 1e-14;
        (measured, tol)
    };
    let [x0, x1, x2] = XI_CONVERGENCE;
    [pair(x0, x1), pair(x1, x2)]
}

fn assert_converges(table: &[Row], label: &str, terms: &[Term], level: Option<Lubrication>) {
    for (k, (measured, tol)) in drifts(table, terms, level).into_iter().enumerate() {
        assert!(measured <= tol, "{label}: |d(xi_{k}) - d(xi_{})| = {measured:.3e} exceeds tolerance {tol:.3e}", k + 1);
    }
}

// ------------------------------------------------------------------------------------------------
// (1) convergence of exact - ours for every tabulated lambda and singular function
// ------------------------------------------------------------------------------------------------

/// Reference: Townsend (2023) table. For every lambda in {0.01, 0.1, 1, 10, 100}, every singular
/// function (X^A, Y^A, Y^B, Y^C, X^G, Y^G, Y^H, X^M, Y^M) and both 11 and 12: the difference
/// `exact - ours(Full)` stops changing as xi -> 0, within the truncation tolerance of the module
/// doc. This fixes both the 1/xi and the ln(1/xi) coefficients.
#[test]
fn difference_to_exact_converges_as_gap_closes() {
    let table = load_table();
    let mut worst: f64 = 0.0;
    for &lambda in &LAMBDAS {
        for f in FUNCS {
            for gamma in [0u8, 1] {
                let terms = [Term { coef: 1.0, lambda_eval: lambda, gamma, f }];
                let label = format!("{}{} lambda={lambda}", f.name, if gamma == 0 { "11" } else { "12" });
                assert_converges(&table, &label, &terms, Some(Lubrication::Full));
                for (m, t) in drifts(&table, &terms, Some(Lubrication::Full)) {
                    worst = worst.max(m / t);
                }
            }
        }
    }
    println!("worst measured drift / tolerance over 90 functions: {worst:.3}");
}

/// Control: the convergence test has teeth. Dropping the log terms (`Squeeze`) must make it fail
/// for every function whose log coefficient is non-zero (all 90 tabulated ones are).
#[test]
fn squeeze_only_fails_the_convergence_test() {
    let table = load_table();
    for &lambda in &LAMBDAS {
        for f in FUNCS {
            for gamma in [0u8, 1] {
                let terms = [Term { coef: 1.0, lambda_eval: lambda, gamma, f }];
                let [(m0, t0), (m1, t1)] = drifts(&table, &terms, Some(Lubrication::Squeeze));
                assert!(
                    m0 > t0 && m1 > t1,
                    "{}{gamma} lambda={lambda}: squeeze-only unexpectedly converges ({m0:.2e}/{t0:.2e}, {m1:.2e}/{t1:.2e})",
                    f.name
                );
            }
        }
    }
}

// ------------------------------------------------------------------------------------------------
// Least-squares fit of the near-field rows (evidence table of docs/lubrication.md)
// ------------------------------------------------------------------------------------------------

/// Fit `a/xi + b ln(1/xi) + c + e xi ln(1/xi)` to the near-field rows (xi <= 0.02) of one
/// function, relative weighting (the table's rounding is relative). Returns (a, b).
fn fit_near_field(table: &[Row], lambda: f64, gamma: u8, col: usize) -> (f64, f64) {
    let rows: Vec<&Row> =
        table.iter().filter(|r| same(r.lambda, lambda) && r.gamma == gamma && r.s - 2.0 <= XI_NEAR_FIELD_MAX + 1e-12).collect();
    assert_eq!(rows.len(), 11, "near-field rows for lambda={lambda}");
    let basis = |xi: f64| [1.0 / xi, (1.0 / xi).ln(), 1.0, xlnx(xi)];
    let n = rows.len();
    let mut a = DMatrix::<f64>::zeros(n, 4);
    let mut y = DVector::<f64>::zeros(n);
    for (i, r) in rows.iter().enumerate() {
        let xi = r.s - 2.0;
        let w = 1.0 / r.v[col].abs().max(1e-300);
        for (j, b) in basis(xi).iter().enumerate() {
            a[(i, j)] = b * w;
        }
        y[i] = r.v[col] * w;
    }
    // Column scaling for conditioning.
    let scale: Vec<f64> = (0..4).map(|j| a.column(j).amax().max(1e-300)).collect();
    for (j, &s) in scale.iter().enumerate() {
        a.column_mut(j).iter_mut().for_each(|x| *x /= s);
    }
    let sol = a.svd(true, true).solve(&y, 1e-14).expect("SVD solve");
    (sol[0] / scale[0], sol[1] / scale[1])
}

/// Tolerance on a fitted coefficient: `FIT_TOLERANCE * (max |value| over the near-field rows + 1)`.
/// The table's rounding is 5e-9 of each value, largest at the smallest gap; the least-squares
/// fit (relative weights, 11 rows, 4 unknowns) propagates it with an amplification well below 2
/// (measured worst error 1.3e-6 relative, on X^M_12 at lambda = 1, where max |value| = 1.5e4).
const FIT_TOLERANCE: f64 = 1e-8;

fn fit_tolerance(table: &[Row], lambda: f64, gamma: u8, col: usize) -> f64 {
    let vmax = table
        .iter()
        .filter(|r| same(r.lambda, lambda) && r.gamma == gamma && r.s - 2.0 <= XI_NEAR_FIELD_MAX + 1e-12)
        .map(|r| r.v[col].abs())
        .fold(0.0, f64::max);
    FIT_TOLERANCE * (vmax + 1.0)
}

/// Reference: Townsend (2023) table, near-field rows. The log coefficients fitted from the data
/// agree with ours; prints the evidence table copied into docs/lubrication.md
/// (`cargo test -p oobleck --test resistance_scalars -- --nocapture fitted`).
#[test]
fn fitted_log_coefficients_match_formulas() {
    let table = load_table();
    println!("| lambda | function | ln coeff. 11 (ours) | ln coeff. 11 (fit) | ln coeff. 12 (ours) | ln coeff. 12 (fit) |");
    println!("|---|---|---|---|---|---|");
    for &lambda in &LAMBDAS {
        let c = NearFieldCoefficients::new(lambda);
        let (sing, log) = (c.singular_coefficients(), c.log_coefficients());
        for f in FUNCS {
            let mut cells = Vec::new();
            for gamma in [0u8, 1] {
                let (a_fit, b_fit) = fit_near_field(&table, lambda, gamma, f.col);
                let (a, b) = (f.field(&sing, gamma), f.field(&log, gamma));
                let tol = fit_tolerance(&table, lambda, gamma, f.col);
                assert!((b_fit - b).abs() <= tol, "{} g={gamma} lambda={lambda}: log fit {b_fit} vs {b} (tol {tol:.1e})", f.name);
                assert!((a_fit - a).abs() <= tol, "{} g={gamma} lambda={lambda}: 1/xi fit {a_fit} vs {a} (tol {tol:.1e})", f.name);
                cells.push(format!("{b:+.9} | {b_fit:+.9}"));
            }
            println!("| {lambda} | {} | {} | {} |", f.name, cells[0], cells[1]);
        }
    }
    println!();
    println!("| lambda | function | 1/xi coeff. 11 (ours) | 1/xi coeff. 11 (fit) | 1/xi coeff. 12 (ours) | 1/xi coeff. 12 (fit) |");
    println!("|---|---|---|---|---|---|");
    for &lambda in &LAMBDAS {
        let sing = NearFieldCoefficients::new(lambda).singular_coefficients();
        for f in [func("XA"), func("XG"), func("XM")] {
            let mut cells = Vec::new();
            for gamma in [0u8, 1] {
                let (a_fit, _) = fit_near_field(&table, lambda, gamma, f.col);
                cells.push(format!("{:+.9} | {a_fit:+.9}", f.field(&sing, gamma)));
            }
            println!("| {lambda} | {} | {} | {} |", f.name, cells[0], cells[1]);
        }
    }
}

// ------------------------------------------------------------------------------------------------
// (2) leading squeeze coefficient of X^A_11
// ------------------------------------------------------------------------------------------------

/// Reference: Jeffrey & Onishi (1984) sec. 3, Townsend (2023) eq. (10), README of the table:
/// `X^A_11 ~ g1/xi`, `g1 = 2 lambda^2/(1+lambda)^3`; checked on our output for tabulated and
/// untabulated lambda, and on the coefficient fitted from the table.
#[test]
fn leading_squeeze_coefficient_of_xa11() {
    let table = load_table();
    for lambda in [0.01_f64, 0.1, 0.25, 0.5, 1.0, 2.0, 3.7, 10.0, 100.0] {
        let g1 = 2.0 * lambda * lambda / (1.0 + lambda).powi(3);
        let c = NearFieldCoefficients::new(lambda);
        let xi = 1e-3;
        let sq = c.evaluate(xi, Lubrication::Squeeze);
        assert!((sq.xa11 * xi - g1).abs() <= 1e-14 * g1, "lambda={lambda}: {} vs {g1}", sq.xa11 * xi);
        assert!((sq.xa12 * xi + g1).abs() <= 1e-14 * g1);
        // Squeeze keeps only X^A, X^G, X^M.
        for v in [sq.ya11, sq.ya12, sq.yb11, sq.yb12, sq.yc11, sq.yc12, sq.yg11, sq.yg12, sq.yh11, sq.yh12, sq.ym11, sq.ym12] {
            assert_eq!(v, 0.0);
        }
        if LAMBDAS.iter().any(|&l| same(l, lambda)) {
            let (a_fit, _) = fit_near_field(&table, lambda, 0, XA);
            assert!((a_fit - g1).abs() <= 1e-7 * g1, "lambda={lambda}: fitted g1 {a_fit} vs {g1}");
        }
    }
    // lambda = 1: g1 = 1/4 (equal spheres).
    assert!((NearFieldCoefficients::new(1.0).singular_coefficients().xa11 - 0.25).abs() < 1e-15);
}

// ------------------------------------------------------------------------------------------------
// (3) lambda = 1 log coefficients
// ------------------------------------------------------------------------------------------------

/// Reference: README of the table (Jeffrey & Onishi 1984; Jeffrey 1992): for lambda = 1, the log
/// coefficients are X^A 9/40, Y^A 1/6, Y^B -1/4, Y^C 1/5, and X^G has leading 1/xi coefficient 3/8.
/// Checked on our coefficients, on our `evaluate` output, and on the fit to the table.
#[test]
fn equal_sphere_log_coefficients() {
    let table = load_table();
    let c = NearFieldCoefficients::new(1.0);
    let xi = 1e-3;
    let full = c.evaluate(xi, Lubrication::Full);
    let sq = c.evaluate(xi, Lubrication::Squeeze);
    let ln = (1.0 / xi).ln();
    let cases: [(&str, Getter, f64, usize); 4] = [
        ("XA", |p| p.xa11, 9.0 / 40.0, XA),
        ("YA", |p| p.ya11, 1.0 / 6.0, YA),
        ("YB", |p| p.yb11, -1.0 / 4.0, YB),
        ("YC", |p| p.yc11, 1.0 / 5.0, YC),
    ];
    for (name, get, expected, col) in cases {
        let from_eval = (get(&full) - get(&sq)) / ln;
        assert!((from_eval - expected).abs() < 1e-13, "{name}: {from_eval} vs {expected}");
        assert!((get(&c.log_coefficients()) - expected).abs() < 1e-15);
        let (_, b_fit) = fit_near_field(&table, 1.0, 0, col);
        assert!((b_fit - expected).abs() < 1e-6, "{name}: fitted {b_fit} vs {expected}");
    }
    assert!((c.singular_coefficients().xg11 - 3.0 / 8.0).abs() < 1e-15);
    let (a_fit, _) = fit_near_field(&table, 1.0, 0, XG);
    assert!((a_fit - 3.0 / 8.0).abs() < 1e-7, "XG11 fitted leading coefficient {a_fit}");
}

// ------------------------------------------------------------------------------------------------
// (4) exchange symmetry (21, 22 from 11, 12 at 1/lambda) and 11/12 relations
// ------------------------------------------------------------------------------------------------

/// Radius power n of the normalisation (A: 1; B, G: 2; C, H, M: 3), by table column.
fn radius_power(col: usize) -> i32 {
    match col {
        XA | YA => RADIUS_POWER_A,
        YB | XG | YG => RADIUS_POWER_BG,
        _ => RADIUS_POWER_CHM,
    }
}

/// Reference: Townsend (2023) table, all 38 gaps. Reciprocity of the symmetric blocks
/// (A_21 = A_12^T, C_21 = C_12^T, M_21 = M_12^T) together with the exchange rule
/// `f21(lambda) = lambda^n f12(1/lambda)` (a1-normalisation) predicts
/// `f12(lambda) = lambda^n f12(1/lambda)` EXACTLY, for X^A, Y^A, X^C, Y^C, X^M, Y^M, Z^M.
/// Tolerance: 2e-8 relative on the near-field rows (two 9-digit roundings); 2e-5 on the
/// Lamb's-method rows (s' >= 2.025, where the tabulated series solution has converged to ~1e-5 at
/// the smallest gaps: measured 7.8e-6 for X^M at lambda = 100, s' = 2.025).
#[test]
fn reciprocity_of_symmetric_blocks_in_a1_units() {
    let table = load_table();
    let mut checked = 0;
    for (lam, inv) in [(10.0, 0.1), (100.0, 0.01)] {
        for col in [XA, YA, XC, YC, XM, YM, ZM] {
            let n = radius_power(col);
            for r in table.iter().filter(|r| same(r.lambda, lam) && r.gamma == 1) {
                let xi = r.s - 2.0;
                let lhs = r.v[col];
                let rhs = lam.powi(n) * exact(&table, inv, 1, col, xi);
                let tol_rel = if xi <= XI_NEAR_FIELD_MAX + 1e-12 { 2e-8 } else { 2e-5 };
                assert!(
                    (lhs - rhs).abs() <= tol_rel * lhs.abs().max(rhs.abs()) + 1e-15,
                    "col {col} lambda={lam} s'={}: {lhs} vs {rhs}",
                    r.s
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 2 * 7 * 38);
    // Ours satisfy the same relation exactly, for any lambda (singular and log coefficients).
    for &lam in &[0.01, 0.1, 0.37, 1.0, 2.9, 10.0, 100.0] {
        let (a, b) = (NearFieldCoefficients::new(lam), NearFieldCoefficients::new(1.0 / lam));
        for (pa, pb) in [(a.singular_coefficients(), b.singular_coefficients()), (a.log_coefficients(), b.log_coefficients())] {
            for (x, y, n) in
                [(pa.xa12, pb.xa12, 1), (pa.ya12, pb.ya12, 1), (pa.yc12, pb.yc12, 3), (pa.xm12, pb.xm12, 3), (pa.ym12, pb.ym12, 3)]
            {
                let y = lam.powi(n) * y;
                assert!((x - y).abs() <= 1e-13 * x.abs().max(y.abs()) + 1e-300, "lambda={lam}: {x} vs {y}");
            }
        }
    }
}

/// The relations, at singular + log order, that involve the 22 and 21 functions, written with the
/// exchange rule `f22(lambda) = p lambda^n f11(1/lambda)`, `f21(lambda) = p lambda^n f12(1/lambda)`
/// (p = -1 for B and G). Each is `sum coef f = O(1)` (no 1/xi, no log).
fn exchange_relations(lam: f64) -> Vec<(String, Vec<Term>)> {
    let inv = 1.0 / lam;
    let p1 = 1.0 + lam;
    vec![
        // Equal and opposite squeeze forces: X^A_22 = X^A_11 (and Y^A), X^A_22 = lambda X^A_11(1/lambda).
        (format!("XA22 - XA11, lambda={lam}"), vec![term(lam, inv, 0, "XA"), term(-1.0, lam, 0, "XA")]),
        (format!("YA22 - YA11, lambda={lam}"), vec![term(lam, inv, 0, "YA"), term(-1.0, lam, 0, "YA")]),
        // Force on 2 from a rigid translation: X^A_22 + X^A_21 with X^A_21 = X^A_12 (reciprocity).
        (format!("XA22 + XA21, lambda={lam}"), vec![term(lam, inv, 0, "XA"), term(1.0, lam, 1, "XA")]),
        // Tangential force on 1 for a rigid rotation of the pair: 3 (1+l) Y^A_11 + 2 (Y^B_11 + Y^B_21),
        // Y^B_21(l) = -l^2 Y^B_12(1/l): checks the parity sign and l^2 of the B exchange rule.
        (
            format!("3(1+l)YA11 + 2(YB11 + YB21), lambda={lam}"),
            vec![term(3.0 * p1, lam, 0, "YA"), term(2.0, lam, 0, "YB"), term(-2.0 * lam * lam, inv, 1, "YB")],
        ),
        // Force on 1 when both spheres move with the fluid at the contact point, normal part:
        // 3 (1+l) X^A_11 - 2 (X^G_11 + X^G_21), X^G_21(l) = -l^2 X^G_12(1/l) (G~_12 = G_21^T).
        (
            format!("3(1+l)XA11 - 2(XG11 + XG21), lambda={lam}"),
            vec![term(3.0 * p1, lam, 0, "XA"), term(-2.0, lam, 0, "XG"), term(2.0 * lam * lam, inv, 1, "XG")],
        ),
        // ... tangential part: 3 (1+l) Y^A_11 - 4 (Y^G_11 + Y^G_21), Y^G_21(l) = -l^2 Y^G_12(1/l).
        (
            format!("3(1+l)YA11 - 4(YG11 + YG21), lambda={lam}"),
            vec![term(3.0 * p1, lam, 0, "YA"), term(-4.0, lam, 0, "YG"), term(4.0 * lam * lam, inv, 1, "YG")],
        ),
    ]
}

/// The 11/12 relations at singular + log order (sphere 1 only; same lambda).
fn self_relations(lam: f64) -> Vec<(String, Vec<Term>)> {
    let p1 = 1.0 + lam;
    let mut v = Vec::new();
    // Rigid translation of the pair: no singular force, torque or stresslet on 1.
    for name in ["XA", "YA", "YB", "XG", "YG"] {
        v.push((format!("{name}11 + {name}12, lambda={lam}"), vec![term(1.0, lam, 0, name), term(1.0, lam, 1, name)]));
    }
    // Rigid rotation of the pair about the contact point: torque and stresslet on 1.
    v.push((
        format!("YC11 + YC12 + (1+l)/2 YB11, lambda={lam}"),
        vec![term(1.0, lam, 0, "YC"), term(1.0, lam, 1, "YC"), term(0.5 * p1, lam, 0, "YB")],
    ));
    v.push((
        format!("YH11 + YH12 - (1+l)/2 YG11, lambda={lam}"),
        vec![term(1.0, lam, 0, "YH"), term(1.0, lam, 1, "YH"), term(-0.5 * p1, lam, 0, "YG")],
    ));
    // Both spheres moving with the fluid velocity at the contact point, in a strain: stresslet on 1.
    v.push((
        format!("XM11 + XM12 - (2/5)(1+l) XG11, lambda={lam}"),
        vec![term(1.0, lam, 0, "XM"), term(1.0, lam, 1, "XM"), term(-0.4 * p1, lam, 0, "XG")],
    ));
    v.push((
        format!("YM11 + YM12 - (3/5)(1+l) YG11, lambda={lam}"),
        vec![term(1.0, lam, 0, "YM"), term(1.0, lam, 1, "YM"), term(-0.6 * p1, lam, 0, "YG")],
    ));
    v
}

/// Our coefficients satisfy a relation exactly (both 1/xi and log parts cancel).
fn assert_ours_cancel(label: &str, terms: &[Term]) {
    for level in [Lubrication::Squeeze, Lubrication::Full] {
        for xi in [1e-4, 3e-2] {
            let sum = combo_ours(terms, xi, level);
            let scale: f64 = terms
                .iter()
                .map(|t| (t.coef * t.f.field(&NearFieldCoefficients::new(t.lambda_eval).evaluate(xi, level), t.gamma)).abs())
                .sum();
            assert!(sum.abs() <= 1e-13 * scale + 1e-300, "{label} ({level:?}, xi={xi}): ours sum to {sum:e} (scale {scale:e})");
        }
    }
}

/// Reference: Townsend (2023) table, rows of lambda and 1/lambda (pairs 0.1/10, 0.01/100, and 1/1).
/// The 22 and 21 functions built from the tabulated 11/12 functions at 1/lambda with the exchange
/// rule obey the physical relations of `exchange_relations` (the sum has no 1/xi or log term: it
/// converges as xi -> 0 with the tolerance of the module doc); our functions satisfy them exactly
/// for any lambda.
#[test]
fn exchange_rule_for_21_and_22_is_consistent_with_table() {
    let table = load_table();
    for &lam in &LAMBDAS {
        for (label, terms) in exchange_relations(lam) {
            assert_converges(&table, &label, &terms, None);
            assert_ours_cancel(&label, &terms);
        }
    }
    for &lam in &[0.37, 2.9, 1e-3, 1e3] {
        for (label, terms) in exchange_relations(lam) {
            assert_ours_cancel(&label, &terms);
        }
    }
    // Controls: with the wrong parity sign for B or G (f21 = +l^2 f12(1/l)), or without the
    // lambda^n rescaling, the exact combination keeps a log (or 1/xi) term and fails. (Not at
    // lambda = 0.01: there the wrong-parity Y^B_21 term is ~4e-5 ln(1/xi), below the truncation
    // tolerance; measured drift/tolerance >= 8.7 at the lambdas used.)
    for lam in [0.1, 10.0, 100.0] {
        let inv = 1.0 / lam;
        let p1 = 1.0 + lam;
        let wrong: [(&str, Vec<Term>); 4] = [
            ("B parity", vec![term(3.0 * p1, lam, 0, "YA"), term(2.0, lam, 0, "YB"), term(2.0 * lam * lam, inv, 1, "YB")]),
            ("B no l^2", vec![term(3.0 * p1, lam, 0, "YA"), term(2.0, lam, 0, "YB"), term(-2.0, inv, 1, "YB")]),
            ("G parity", vec![term(3.0 * p1, lam, 0, "XA"), term(-2.0, lam, 0, "XG"), term(-2.0 * lam * lam, inv, 1, "XG")]),
            ("A no l", vec![term(1.0, inv, 0, "XA"), term(-1.0, lam, 0, "XA")]),
        ];
        for (what, terms) in wrong {
            let [(m0, t0), (m1, t1)] = drifts(&table, &terms, None);
            assert!(m0 > t0 && m1 > t1, "{what} error not detected at lambda={lam} ({:.1}, {:.1})", m0 / t0, m1 / t1);
        }
    }
}

/// Reference: Townsend (2023) table. The 11/12 relations of `self_relations` hold in the table at
/// singular + log order (the combination converges as xi -> 0) and exactly for our functions.
/// Also the simple proportionalities of the module doc: X^M_12 = lambda X^M_11 (1/xi part) and
/// Y^C_12 = (lambda/4) Y^C_11 (log part).
#[test]
fn relations_between_11_and_12_functions() {
    let table = load_table();
    for &lam in &LAMBDAS {
        for (label, terms) in self_relations(lam) {
            assert_converges(&table, &label, &terms, None);
            assert_ours_cancel(&label, &terms);
        }
    }
    for &lam in &[0.37, 2.9, 1e-3, 1e3] {
        for (label, terms) in self_relations(lam) {
            assert_ours_cancel(&label, &terms);
        }
        let c = NearFieldCoefficients::new(lam);
        let (s, l) = (c.singular_coefficients(), c.log_coefficients());
        assert!((s.xm12 - lam * s.xm11).abs() <= 1e-14 * s.xm12.abs());
        assert!((l.yc12 - 0.25 * lam * l.yc11).abs() <= 1e-14 * l.yc12.abs());
        // Y functions have no 1/xi term.
        for v in [s.ya11, s.ya12, s.yb11, s.yb12, s.yc11, s.yc12, s.yg11, s.yg12, s.yh11, s.yh12, s.ym11, s.ym12] {
            assert_eq!(v, 0.0);
        }
    }
}

/// The table itself: X^C and Z^M have no singular or log term (they are not in `PairScalars`):
/// between xi = 1e-5 and 1e-3 they change by less than the xi ln(1/xi) scale allows, far less
/// than any log term would (reference: Townsend 2023 eqs. for X^C, Z^M; Jeffrey 1992 eq. 79b).
#[test]
fn xc_and_zm_are_not_singular() {
    let table = load_table();
    for &lam in &LAMBDAS {
        for gamma in [0u8, 1] {
            for col in [XC, ZM] {
                let a = exact(&table, lam, gamma, col, 1e-5);
                let b = exact(&table, lam, gamma, col, 1e-3);
                // |g3| of X^C is lambda^2/(4(1+lambda)), of Z^M 3(lambda^2+lambda^4)/(10(1+lambda)^3)
                // (a1-normalisation): bound by (1+lambda)^2 for all tabulated lambda.
                let bound = (1.0 + lam).powi(2) * xlnx(1e-3) + 1e-8 * a.abs().max(b.abs());
                assert!((a - b).abs() <= bound, "col {col} gamma {gamma} lambda={lam}: {a} -> {b}");
            }
        }
    }
}

/// Construction: lambda = a2/a1 must be positive and finite (documented panic).
#[test]
#[should_panic(expected = "lambda")]
fn rejects_non_positive_lambda() {
    let _ = NearFieldCoefficients::new(0.0);
}

/// `Full` = `Squeeze` + log coefficients * ln(1/xi), field by field (the API contract of
/// `evaluate`); `lambda()` returns the ratio given to `new`.
#[test]
fn lambda_accessor_and_full_contains_squeeze() {
    for &lam in &[0.01, 1.0, 7.0] {
        let c = NearFieldCoefficients::new(lam);
        assert_eq!(c.lambda(), lam);
        let xi = 1e-2;
        let (f, s) = (c.evaluate(xi, Lubrication::Full), c.evaluate(xi, Lubrication::Squeeze));
        let ln = (1.0 / xi).ln();
        let l = c.log_coefficients();
        assert!((f.xa11 - s.xa11 - l.xa11 * ln).abs() < 1e-12 * f.xa11.abs());
        assert!((f.xm12 - s.xm12 - l.xm12 * ln).abs() < 1e-12 * f.xm12.abs().max(1.0));
        assert!((f.yh12 - l.yh12 * ln).abs() < 1e-15);
    }
}
