//! The modified Bessel function of the second kind K1, for the coherence of an isotropic road.
//!
//! Polynomial approximations of Abramowitz and Stegun 9.8.3-9.8.4 (I1) and 9.8.7-9.8.8 (K1):
//! absolute error below 8e-9 of x K1(x) for x <= 2, relative error below 2.2e-7 for x >= 2.

/// I1(x) for |x| <= 3.75 (A&S 9.8.3), used by [`k1`] below x = 2.
fn i1_small(x: f64) -> f64 {
    let t = (x / 3.75) * (x / 3.75);
    x * (0.5
        + t * (0.878_905_94
            + t * (0.514_988_69
                + t * (0.150_849_34 + t * (0.026_587_33 + t * (0.003_015_32 + t * 0.000_324_11))))))
}

/// K1(x) for x > 0.
pub fn k1(x: f64) -> f64 {
    debug_assert!(x > 0.0);
    if x <= 2.0 {
        let y = x * x / 4.0;
        (x / 2.0).ln() * i1_small(x)
            + (1.0 / x)
                * (1.0
                    + y * (0.154_431_44
                        + y * (-0.672_785_79
                            + y * (-0.181_568_97
                                + y * (-0.019_194_02 + y * (-0.001_104_04 + y * -0.000_046_86))))))
    } else {
        let y = 2.0 / x;
        (-x).exp() / x.sqrt()
            * (1.253_314_14
                + y * (0.234_986_19
                    + y * (-0.036_556_20
                        + y * (0.015_042_68
                            + y * (-0.007_803_53 + y * (0.003_256_14 + y * -0.000_682_45))))))
    }
}

/// x K1(x), which tends to 1 as x -> 0 (and is 1 at x = 0).
pub fn x_k1(x: f64) -> f64 {
    if x == 0.0 { 1.0 } else { x * k1(x) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference values of K1 (A&S Table 9.8; the digits as printed by scipy.special.k1).
    #[test]
    fn k1_matches_tabulated_values() {
        let table = [
            (0.01, 99.973_894_118_296_23),
            (0.1, 9.853_844_780_870_606),
            (0.5, 1.656_441_120_003_300_7),
            (1.0, 0.601_907_230_197_234_6),
            (2.0, 0.139_865_881_816_522_46),
            (2.5, 0.073_890_816_347_747_05),
            (5.0, 0.004_044_613_445_452_163),
            (10.0, 1.864_877_345_382_558_5e-5),
            (20.0, 5.883_057_969_557_038e-10),
        ];
        for (x, want) in table {
            let got = k1(x);
            // The A&S error bounds: 8e-9 on x K1(x) below 2, 2.2e-7 relative above.
            let tol = if x <= 2.0 { 8e-9 / x } else { 2.2e-7 * want };
            assert!((got - want).abs() <= tol, "K1({x}) = {got}, table {want}");
        }
        assert_eq!(x_k1(0.0), 1.0);
        assert!((x_k1(1e-6) - 1.0).abs() < 1e-9);
    }
}
