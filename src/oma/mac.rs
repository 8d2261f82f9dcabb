//! The modal assurance criterion (Allemang & Brown 1982): MAC(a, b) = |a^H b|^2 / ((a^H a)(b^H b)),
//! in [0, 1], blind to each vector's scale and common phase; and the modal phase collinearity of
//! one complex shape.

use faer::c64;

/// MAC of two complex shapes of the same length (0 when either is zero).
pub fn mac(a: &[c64], b: &[c64]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    let mut cross = c64::new(0.0, 0.0);
    let (mut aa, mut bb) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        cross += x.conj() * y;
        aa += x.norm_sqr();
        bb += y.norm_sqr();
    }
    if aa == 0.0 || bb == 0.0 {
        return 0.0;
    }
    cross.norm_sqr() / (aa * bb)
}

/// MAC of a complex shape and a real one (a model's mode at the sensors).
pub fn mac_real(a: &[c64], b: &[f64]) -> f64 {
    let b: Vec<c64> = b.iter().map(|&v| c64::new(v, 0.0)).collect();
    mac(a, &b)
}

/// The modal phase collinearity of a complex shape (Pappa et al. 1993): 1 for a real (normal)
/// mode, whose entries lie on one line through the origin of the complex plane, down to 0 for
/// entries spread in every direction. With S_xx = Re.Re, S_yy = Im.Im, S_xy = Re.Im:
/// MPC = ((S_xx - S_yy)^2 + 4 S_xy^2) / (S_xx + S_yy)^2.
pub fn mpc(shape: &[c64]) -> f64 {
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for v in shape {
        sxx += v.re * v.re;
        syy += v.im * v.im;
        sxy += v.re * v.im;
    }
    let total = sxx + syy;
    if total == 0.0 {
        return 0.0;
    }
    ((sxx - syy).powi(2) + 4.0 * sxy * sxy) / (total * total)
}

/// The shape scaled so that its largest entry (by modulus; the first of equal ones) is 1 + 0i.
pub fn normalise_to_largest(shape: &[c64]) -> Vec<c64> {
    let mut best = 0;
    for (i, v) in shape.iter().enumerate() {
        if v.norm() > shape[best].norm() {
            best = i;
        }
    }
    let pivot = shape.get(best).copied().unwrap_or(c64::new(1.0, 0.0));
    if pivot.norm() == 0.0 {
        return shape.to_vec();
    }
    shape.iter().map(|v| v / pivot).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn real(v: &[f64]) -> Vec<c64> {
        v.iter().map(|&x| c64::new(x, 0.0)).collect()
    }

    #[test]
    fn mac_is_one_for_scaled_and_rotated_copies_and_zero_for_orthogonal_ones() {
        let a = real(&[1.0, 2.0, -0.5]);
        let rotated: Vec<c64> = a.iter().map(|v| v * c64::from_polar(3.0, 0.7)).collect();
        assert!((mac(&a, &rotated) - 1.0).abs() < 1e-15);
        let b = real(&[2.0, -1.0, 0.0]);
        assert!(mac(&a, &b).abs() < 1e-15);
        // Hand value: a = (1, 0), b = (1, 1): |1|^2 / (1 * 2) = 0.5.
        assert!((mac(&real(&[1.0, 0.0]), &real(&[1.0, 1.0])) - 0.5).abs() < 1e-15);
        assert_eq!(mac(&real(&[0.0, 0.0]), &a[..2]), 0.0);
    }

    #[test]
    fn mpc_is_one_for_a_rotated_real_mode_and_zero_for_a_circular_one() {
        let rotated: Vec<c64> = [1.0, -2.0, 0.5]
            .iter()
            .map(|&v| c64::from_polar(v, 0.0) * c64::from_polar(1.0, 1.1))
            .collect();
        assert!((mpc(&rotated) - 1.0).abs() < 1e-14);
        let circular = [c64::new(1.0, 0.0), c64::new(0.0, 1.0)];
        assert!(mpc(&circular).abs() < 1e-15);
    }

    #[test]
    fn normalised_shape_has_its_largest_entry_at_one() {
        let s = [c64::new(0.0, 1.0), c64::new(0.0, -3.0)];
        let n = normalise_to_largest(&s);
        assert!((n[1] - c64::new(1.0, 0.0)).norm() < 1e-15);
        assert!((n[0] - c64::new(-1.0 / 3.0, 0.0)).norm() < 1e-15);
    }
}
