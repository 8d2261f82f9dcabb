//! The displacement field inside a frame member, from its nodal DOFs with the element's own shape
//! functions (linear axial and torsion, cubic Hermite bending), and its expression in reduced DOFs.
//!
//! The same interpolation N gives a moving wheel's deck displacement (w = N q) and, transposed,
//! the consistent nodal forces of a point force (f = N^T F, [`super::loads`]), so work is
//! conserved between the vehicle and the bridge.

use nalgebra::{SMatrix, Vector3};

use super::assembly::FeModel;
use super::bridge::Bridge;
use super::element::LocalAxes;

/// Rows over a member's 12 global DOFs (ux uy uz rx ry rz of node i, then of node j).
pub type Rows3 = SMatrix<f64, 3, 12>;

/// A sparse row over reduced DOFs: (reduced DOF, coefficient), each DOF once.
pub type SparseRow = Vec<(usize, f64)>;

/// The field of a member at one point of its axis, in global components.
#[derive(Clone, Debug, PartialEq)]
pub struct MemberField {
    /// Translation (ux, uy, uz) of the axis point.
    pub translation: Rows3,
    /// Rotation (rx, ry, rz) of the cross-section there.
    pub rotation: Rows3,
    /// Derivatives along the axis, per m.
    pub translation_slope: Rows3,
    pub rotation_slope: Rows3,
}

/// Hermite shape functions at s (0 at node i, 1 at node j) for length l, with their first and
/// second derivatives by s: [h1, h2, h3, h4] (h2, h4 carry the end slopes, scaled by l).
fn hermite(s: f64, l: f64) -> [[f64; 4]; 3] {
    let (s2, s3) = (s * s, s * s * s);
    [
        [
            1.0 - 3.0 * s2 + 2.0 * s3,
            l * (s - 2.0 * s2 + s3),
            3.0 * s2 - 2.0 * s3,
            l * (-s2 + s3),
        ],
        [
            -6.0 * s + 6.0 * s2,
            l * (1.0 - 4.0 * s + 3.0 * s2),
            6.0 * s - 6.0 * s2,
            l * (-2.0 * s + 3.0 * s2),
        ],
        [
            -6.0 + 12.0 * s,
            l * (-4.0 + 6.0 * s),
            6.0 - 12.0 * s,
            l * (-2.0 + 6.0 * s),
        ],
    ]
}

/// The local rows of a member's field at fraction `s` (clamped to [0, 1]) over its 12 local
/// DOFs: translation, rotation and their d/dx.
///
/// Local DOFs per node: u v w theta_x theta_y theta_z; v(s) uses theta_z = dv/dx, w(s) uses
/// theta_y = -dw/dx (the element's conventions).
fn local_rows(l: f64, s: f64) -> [Rows3; 4] {
    let s = s.clamp(0.0, 1.0);
    let [h, dh, ddh] = hermite(s, l);
    let mut t = Rows3::zeros();
    let mut r = Rows3::zeros();
    let mut dt = Rows3::zeros();
    let mut dr = Rows3::zeros();
    let v_dofs = [1, 5, 7, 11];
    let w_dofs = [2, 4, 8, 10];
    let w_sign = [1.0, -1.0, 1.0, -1.0];
    t[(0, 0)] = 1.0 - s;
    t[(0, 6)] = s;
    dt[(0, 0)] = -1.0 / l;
    dt[(0, 6)] = 1.0 / l;
    r[(0, 3)] = 1.0 - s;
    r[(0, 9)] = s;
    dr[(0, 3)] = -1.0 / l;
    dr[(0, 9)] = 1.0 / l;
    for k in 0..4 {
        // v and theta_z = v'.
        t[(1, v_dofs[k])] = h[k];
        dt[(1, v_dofs[k])] = dh[k] / l;
        r[(2, v_dofs[k])] = dh[k] / l;
        dr[(2, v_dofs[k])] = ddh[k] / (l * l);
        // w and theta_y = -w'.
        t[(2, w_dofs[k])] = w_sign[k] * h[k];
        dt[(2, w_dofs[k])] = w_sign[k] * dh[k] / l;
        r[(1, w_dofs[k])] = -w_sign[k] * dh[k] / l;
        dr[(1, w_dofs[k])] = -w_sign[k] * ddh[k] / (l * l);
    }
    [t, r, dt, dr]
}

/// The field at fraction `s` in [0, 1] of a member with local axes `axes`.
pub fn member_field(axes: &LocalAxes, s: f64) -> MemberField {
    let [t, r, dt, dr] = local_rows(axes.length_m, s);
    // Global: R^T (local rows) T, R's rows the local axes.
    let rotation = SMatrix::<f64, 3, 3>::from_fn(|i, j| axes.axes[i][j]);
    let transform = axes.transformation();
    let global = |m: Rows3| rotation.transpose() * m * transform;
    MemberField {
        translation: global(t),
        rotation: global(r),
        translation_slope: global(dt),
        rotation_slope: global(dr),
    }
}

/// What a point of the deck surface takes from a member's field at one point of its axis:
/// global rows over the member's 12 DOFs of u_y, u_z and theta_x, and of their derivatives along
/// the axis (per m). The rows of [`member_field`] with only the products these three need.
#[derive(Clone, Debug)]
pub struct SurfaceField {
    /// u_y, u_z, theta_x.
    value: [[f64; 12]; 3],
    /// d/d(arc) of u_y, u_z, theta_x.
    slope: [[f64; 12]; 3],
}

/// The surface rows at fraction `s` of a member with local axes `axes`.
pub fn surface_field(axes: &LocalAxes, s: f64) -> SurfaceField {
    let [t, r, dt, dr] = local_rows(axes.length_m, s);
    let a = &axes.axes;
    SurfaceField {
        value: [
            global_row(a, &t, 1),
            global_row(a, &t, 2),
            global_row(a, &r, 0),
        ],
        slope: [
            global_row(a, &dt, 1),
            global_row(a, &dt, 2),
            global_row(a, &dr, 0),
        ],
    }
}

/// Row `i` of R^T L T (R's rows the local axes `a`, T = diag(R, R, R, R)) with `member_field`'s
/// sums: (R^T L)[i][c] over the local rows in order, then over the entries of T's column in the
/// block of c. The other entries of that column are zeros; adding their zero products changes
/// no nonzero sum, only, at most, the sign of a zero one.
fn global_row(a: &[Vector3<f64>; 3], local: &Rows3, i: usize) -> [f64; 12] {
    let p: [f64; 12] = std::array::from_fn(|c| {
        a[0][i] * local[(0, c)] + a[1][i] * local[(1, c)] + a[2][i] * local[(2, c)]
    });
    std::array::from_fn(|j| {
        let (b, q) = (j / 3 * 3, j % 3);
        p[b] * a[0][q] + p[b + 1] * a[1][q] + p[b + 2] * a[2][q]
    })
}

impl SurfaceField {
    /// The rows of the point at `offset_m` across (global +y) from the axis, rigidly attached
    /// to the cross-section: [vertical u_z + theta_x e, lateral u_y] of the displacement and
    /// of its d/d(arc). Those of [`attached_point`] with the offset (0, e, 0), whose other
    /// terms are products with zero.
    pub fn point(&self, offset_m: f64) -> [[f64; 12]; 4] {
        let vertical = |rows: &[[f64; 12]; 3]| -> [f64; 12] {
            std::array::from_fn(|c| rows[1][c] + rows[2][c] * offset_m)
        };
        [
            vertical(&self.value),
            self.value[0],
            vertical(&self.slope),
            self.slope[0],
        ]
    }
}

/// Rows of the displacement of a point rigidly attached to the cross-section at `offset_m`
/// (global components) from the axis: u + theta x d.
pub fn attached_point(translation: &Rows3, rotation: &Rows3, offset_m: Vector3<f64>) -> Rows3 {
    let mut out = *translation;
    let d = offset_m;
    for c in 0..12 {
        let th = Vector3::new(rotation[(0, c)], rotation[(1, c)], rotation[(2, c)]);
        let add = th.cross(&d);
        for i in 0..3 {
            out[(i, c)] += add[i];
        }
    }
    out
}

/// One row over a member's 12 global DOFs in reduced DOFs (fixed DOFs drop out, rigid-link
/// slaves become their masters' DOFs).
pub fn reduce_row(
    bridge: &Bridge,
    model: &FeModel,
    member: usize,
    row: impl IntoIterator<Item = f64>,
) -> SparseRow {
    let mut out = SparseRow::new();
    reduce_row_into(bridge, model, member, row, &mut out);
    out
}

/// [`reduce_row`] into `out` (its contents replaced, its memory kept).
pub fn reduce_row_into(
    bridge: &Bridge,
    model: &FeModel,
    member: usize,
    row: impl IntoIterator<Item = f64>,
    out: &mut SparseRow,
) {
    let nodes = bridge.members[member].nodes;
    out.clear();
    for (k, value) in row.into_iter().enumerate() {
        if value == 0.0 {
            continue;
        }
        let full = 6 * nodes[k / 6] + k % 6;
        for (r, c) in &model.dof_map[full] {
            match out.iter_mut().find(|(i, _)| i == r) {
                Some(entry) => entry.1 += c * value,
                None => out.push((*r, c * value)),
            }
        }
    }
    // Each DOF once: the order of equal keys cannot matter.
    out.sort_unstable_by_key(|(i, _)| *i);
}

/// The dot product of a sparse row with a dense vector.
pub fn dot(row: &[(usize, f64)], x: &[f64]) -> f64 {
    row.iter().map(|(i, c)| c * x[*i]).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axes(xi: [f64; 3], xj: [f64; 3]) -> LocalAxes {
        let (a, b) = (Vector3::from(xi), Vector3::from(xj));
        LocalAxes::new(a, b, LocalAxes::default_reference(a, b), 0.3).unwrap()
    }

    /// A rigid-body motion of the element's nodes moves every point of the axis rigidly, and
    /// the slopes are the derivatives of the field (central differences).
    #[test]
    fn rigid_motions_are_reproduced_and_slopes_are_derivatives() {
        let (xi, xj) = ([1.0, 2.0, 3.0], [4.0, 1.0, 5.0]);
        let ax = axes(xi, xj);
        let (a, b) = (Vector3::from(xi), Vector3::from(xj));
        let u0 = Vector3::new(0.1, -0.2, 0.3);
        let th = Vector3::new(0.01, 0.02, -0.03);
        let mut d = [0.0; 12];
        for (n, p) in [a, b].iter().enumerate() {
            let u = u0 + th.cross(p);
            for i in 0..3 {
                d[6 * n + i] = u[i];
                d[6 * n + 3 + i] = th[i];
            }
        }
        let d = SMatrix::<f64, 12, 1>::from_column_slice(&d);
        for s in [0.0, 0.2, 0.5, 0.9, 1.0] {
            let f = member_field(&ax, s);
            let p = a + (b - a) * s;
            let expect = u0 + th.cross(&p);
            let got = f.translation * d;
            let rot = f.rotation * d;
            for i in 0..3 {
                assert!(
                    (got[i] - expect[i]).abs() < 1e-12,
                    "s {s}: {got} vs {expect}"
                );
                assert!((rot[i] - th[i]).abs() < 1e-12);
            }
        }
        // Slopes: an arbitrary nodal vector.
        let d = SMatrix::<f64, 12, 1>::from_fn(|i, _| ((i * 7 % 5) as f64 - 2.0) * 0.1);
        let h = 1e-6;
        for s in [0.25, 0.6] {
            let f = member_field(&ax, s);
            let (p, m) = (member_field(&ax, s + h), member_field(&ax, s - h));
            let ds = 2.0 * h * ax.length_m;
            let num_t = (p.translation * d - m.translation * d) / ds;
            let num_r = (p.rotation * d - m.rotation * d) / ds;
            assert!((f.translation_slope * d - num_t).norm() < 1e-7);
            assert!((f.rotation_slope * d - num_r).norm() < 1e-7);
        }
    }

    /// The Hermite oracle of every row built on `member_field` (a control point's, a deck
    /// sensor's, a wheel's): a cubic transverse field p(xi) n across a member (n normal to its
    /// axis e), its nodes carrying p n and the rotation p' e x n, is reproduced exactly between
    /// the nodes, with its slope and rotation, for members along the axes and skewed, rolled or
    /// not: cubic Hermite interpolation is exact for cubics.
    #[test]
    fn a_cubic_bending_field_is_reproduced_between_the_nodes() {
        let p = |x: f64| 0.3 - 0.05 * x + 0.02 * x * x - 0.0011 * x * x * x;
        let dp = |x: f64| -0.05 + 0.04 * x - 0.0033 * x * x;
        for ((xi, xj), roll) in [
            (([0.0, 0.0, 0.0], [8.0, 0.0, 0.0]), 0.0),
            (([0.0, 0.0, 0.0], [8.0, 0.0, 0.0]), 0.4),
            (([3.0, -1.4, 12.0], [11.5, -0.4, 14.3]), 0.7),
        ] {
            let (a, b) = (Vector3::from(xi), Vector3::from(xj));
            let ax = LocalAxes::new(a, b, LocalAxes::default_reference(a, b), roll).unwrap();
            let l = ax.length_m;
            let e = (b - a) / l;
            let other = if e.z.abs() < 0.9 {
                Vector3::z()
            } else {
                Vector3::x()
            };
            for n in [
                e.cross(&other).normalize(),
                e.cross(&e.cross(&other)).normalize(),
            ] {
                let spin = e.cross(&n);
                let mut d = [0.0; 12];
                for (k, x) in [0.0, l].into_iter().enumerate() {
                    for i in 0..3 {
                        d[6 * k + i] = p(x) * n[i];
                        d[6 * k + 3 + i] = dp(x) * spin[i];
                    }
                }
                let d = SMatrix::<f64, 12, 1>::from_column_slice(&d);
                for s in [0.13, 0.37, 0.5, 0.81] {
                    let f = member_field(&ax, s);
                    let x = s * l;
                    let cases = [
                        (f.translation * d, n * p(x)),
                        (f.translation_slope * d, n * dp(x)),
                        (f.rotation * d, spin * dp(x)),
                    ];
                    for (got, expect) in cases {
                        assert!((got - expect).norm() < 1e-12, "s {s}: {got} vs {expect}");
                    }
                }
            }
        }
    }

    /// The surface rows are `attached_point` on `member_field` at the offset (0, e, 0), entry
    /// for entry to the bit (a zero of either sign is a zero: reduced rows drop it), for members
    /// along the axes (the deck's, with many exact zeros) and skewed ones, rolled or not.
    #[test]
    fn surface_rows_are_the_attached_point_rows_to_the_bit() {
        use rand::RngExt as _;
        let mut rng = crate::rng::stream(7, "surface field test");
        let mut uniform = move || rng.random::<f64>();
        let mut members = vec![
            (([0.0, 0.0, 0.0], [8.0, 0.0, 0.0]), 0.0),
            (([3.0, -1.4, 12.0], [11.5, -1.4, 12.3]), 0.0),
            (([0.0, 0.0, 0.0], [0.0, 0.0, 9.0]), 0.0),
            (([0.0, 0.0, 0.0], [5.0, 5.0, 0.0]), 0.7),
        ];
        for _ in 0..40 {
            let mut p = || std::array::from_fn(|_| 20.0 * uniform() - 10.0);
            let (a, b): ([f64; 3], [f64; 3]) = (p(), p());
            members.push((
                (a, b),
                if uniform() < 0.5 {
                    0.0
                } else {
                    3.0 * uniform()
                },
            ));
        }
        let mut compared = 0;
        for ((xi, xj), roll) in members {
            let (a, b) = (Vector3::from(xi), Vector3::from(xj));
            let ax = LocalAxes::new(a, b, LocalAxes::default_reference(a, b), roll).unwrap();
            for k in 0..=20 {
                let s = if k < 20 { uniform() } else { 1.0 };
                let field = member_field(&ax, s);
                let surface = surface_field(&ax, s);
                for e in [0.0, 1.4, -2.35, 4.0 * uniform() - 2.0] {
                    let d = Vector3::new(0.0, e, 0.0);
                    let value = attached_point(&field.translation, &field.rotation, d);
                    let slope = attached_point(&field.translation_slope, &field.rotation_slope, d);
                    let expected = [value.row(2), value.row(1), slope.row(2), slope.row(1)];
                    for (got, want) in surface.point(e).iter().zip(expected) {
                        for (g, w) in got.iter().zip(want.iter()) {
                            let same = g.to_bits() == w.to_bits() || (*g == 0.0 && *w == 0.0);
                            assert!(same, "s {s}, e {e}: {g:e} vs {w:e} ({xi:?} to {xj:?})");
                            compared += usize::from(*w != 0.0);
                        }
                    }
                }
            }
        }
        assert!(compared > 10_000, "{compared} nonzero entries compared");
    }

    #[test]
    fn an_attached_point_follows_the_section_rotation() {
        let ax = axes([0.0, 0.0, 0.0], [10.0, 0.0, 0.0]);
        let f = member_field(&ax, 0.5);
        let p = attached_point(&f.translation, &f.rotation, Vector3::new(0.0, 2.0, 0.0));
        // A torsion theta_x = 0.01 at both nodes lifts a point 2 m to the left by 0.02 m.
        let mut d = SMatrix::<f64, 12, 1>::zeros();
        d[3] = 0.01;
        d[9] = 0.01;
        let u = p * d;
        assert!((u[2] - 0.02).abs() < 1e-15 && u[1].abs() < 1e-15);
    }
}
