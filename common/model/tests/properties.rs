//! Property tests of the model's algebra: eq. (9), eqs. (14)/(15), the invertibility
//! test and repair, and the ψ weights of eq. (16).

use proptest::prelude::*;
use swellcast_model::*;

fn coef(v: &[f64], j: usize) -> f64 {
    if j >= 1 && j <= v.len() {
        v[j - 1]
    } else {
        0.0
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// Eq. (9): (1 − Σα_j Bʲ)(1 − Σθ_j Bʲ) = 1 up to and including Bᵠ.
    #[test]
    fn eq9_truncated_product_is_one(
        alpha in prop::collection::vec(-2.0f64..2.0, 1..12),
        q in 1usize..=MAX_MA_ORDER,
    ) {
        let mut theta = vec![0.0; q];
        ma_from_ar(&alpha, q, &mut theta);
        for k in 1..=q {
            // Coefficient of Bᵏ of the product: −α_k − θ_k + Σ_{i=1..k−1} α_{k−i} θ_i.
            let mut c = -coef(&alpha, k) - theta[k - 1];
            let mut scale = coef(&alpha, k).abs() + theta[k - 1].abs();
            for i in 1..k {
                c += coef(&alpha, k - i) * theta[i - 1];
                scale += (coef(&alpha, k - i) * theta[i - 1]).abs();
            }
            prop_assert!(c.abs() <= 1e-12 * (1.0 + scale), "B^{k}: {c}");
        }
    }

    /// Eq. (14) fitted as in (15): the polynomial reproduces the recursion's ẑ_K(l) for
    /// every l ≥ q − p + 1 (l ≥ q − 2 for p = 3), including l ≤ 0 where ẑ_K(l) = z_{K+l}.
    #[test]
    fn eventual_polynomial_reproduces_the_forecasts(
        p in 1usize..=3,
        theta in prop::collection::vec(-2.0f64..2.0, 1..=MAX_MA_ORDER),
        z in prop::collection::vec(-50.0f64..50.0, 3),
        a in prop::collection::vec(-1.0f64..1.0, MAX_MA_ORDER),
    ) {
        let q = theta.len();
        let mut path = vec![0.0; 40];
        forecast_path(p, &z, &a, &theta, &mut path);
        let n0 = polynomial_first_node(p, q);
        let poly = EventualPolynomial::fit(p, n0, &path[n0 - 1..n0 - 1 + p]);
        let scale = 1.0 + path.iter().chain(&z).fold(0.0f64, |m, v| m.max(v.abs()));
        let first = q as isize - p as isize + 1;
        for l in first.max(-(p as isize) + 1)..=40 {
            let want = if l >= 1 { path[l as usize - 1] } else { z[(-l) as usize] };
            let got = poly.value(l as f64);
            prop_assert!((got - want).abs() <= 1e-9 * scale, "l = {l}: {got} vs {want}");
        }
        // Rate and acceleration are its derivatives: central differences are exact.
        for l in (first.max(1) + 1)..39 {
            let d1 = (poly.value(l as f64 + 1.0) - poly.value(l as f64 - 1.0)) / 2.0;
            prop_assert!((poly.slope(l as f64) - d1).abs() <= 1e-9 * scale);
        }
    }

    /// The repair always yields an invertible θ and leaves invertible θ alone.
    #[test]
    fn repaired_theta_is_invertible(theta in prop::collection::vec(-4.0f64..4.0, 1..=MAX_MA_ORDER)) {
        let mut fixed = theta.clone();
        let how = repair_invertibility(&mut fixed);
        prop_assert!(is_invertible(&fixed), "{theta:?} → {fixed:?} ({how:?})");
        if is_invertible(&theta) {
            prop_assert_eq!(how, Repair::Unchanged);
            prop_assert_eq!(&fixed, &theta);
        } else {
            prop_assert_ne!(how, Repair::Unchanged);
        }
    }

    /// The Schur–Cohn test agrees with the closed-form MA(2) invertibility region
    /// θ_1 + θ_2 < 1, θ_2 − θ_1 < 1, |θ_2| < 1 (away from its boundary).
    #[test]
    fn invertibility_test_matches_the_ma2_triangle(t1 in -3.0f64..3.0, t2 in -2.0f64..2.0) {
        let margins = [1.0 - (t1 + t2), 1.0 - (t2 - t1), 1.0 - t2.abs()];
        prop_assume!(margins.iter().all(|m| m.abs() > 1e-9));
        let inside = margins.iter().all(|&m| m > 0.0);
        prop_assert_eq!(is_invertible(&[t1, t2]), inside);
    }

    /// Eq. (16): (1 − B)ᵖ ψ(B) = θ(B), coefficient by coefficient.
    #[test]
    fn psi_weights_invert_the_differencing(
        p in 1usize..=3,
        theta in prop::collection::vec(-2.0f64..2.0, 1..=MAX_MA_ORDER),
    ) {
        let mut psi = vec![0.0; 30];
        psi_weights(&theta, p, &mut psi);
        // (1 − B)ᵖ = Σ d_i Bⁱ with d_0 = 1, d_i = −c_i.
        let c = diff_coefficients(p);
        for k in 0..30 {
            let mut v = psi[k];
            for i in 1..=p {
                if k >= i {
                    v -= c[i - 1] * psi[k - i];
                }
            }
            let want = if k == 0 { 1.0 } else { -coef(&theta, k) };
            prop_assert!((v - want).abs() <= 1e-9 * (1.0 + psi[k].abs()), "k = {k}");
        }
        let v3 = forecast_variance(&psi, 0.5, 3);
        prop_assert!((v3 - 0.25 * (psi[0].powi(2) + psi[1].powi(2) + psi[2].powi(2))).abs() < 1e-9 * (1.0 + v3));
    }
}
