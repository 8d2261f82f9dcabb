//! Geometric sanity of the members: no two members may share a stretch of space.
//!
//! Two members overlap when they lie on one line (every end point of each within a tolerance of
//! the other's axis) and their extents along it share a positive length. When they also share a
//! node, the chain they form folds back on itself (the second member runs back along the first):
//! the mistake of a pier whose intermediate nodes were placed from the wrong base. Members that
//! merely meet at a node, or cross at a point, are fine. The tolerance is 1e-6 of the longer
//! member's length. A sweep over the members sorted by their smallest x keeps the work near
//! linear for a bridge (only members whose x extents meet are compared).

use nalgebra::Vector3;

use super::parts::{Member, Node};

/// Relative tolerance of the collinearity and overlap tests (of the longer member's length).
const RELATIVE_TOLERANCE: f64 = 1e-6;

/// Two members that share a stretch of space.
#[derive(Clone, Debug, PartialEq)]
pub struct Overlap {
    /// Member indices, `first < second` in the members' order.
    pub first: usize,
    pub second: usize,
    /// The node they share, when the overlap is a chain folding back on itself.
    pub shared_node: Option<usize>,
    /// Length of the shared stretch, m.
    pub length_m: f64,
}

/// The first overlap (lowest `second`, then lowest `first`), if any.
pub fn first_overlap(nodes: &[Node], members: &[Member]) -> Option<Overlap> {
    let ends = |m: &Member| (nodes[m.nodes[0]].position(), nodes[m.nodes[1]].position());
    let min_x = |m: &Member| nodes[m.nodes[0]].x_m.min(nodes[m.nodes[1]].x_m);
    let max_x = |m: &Member| nodes[m.nodes[0]].x_m.max(nodes[m.nodes[1]].x_m);
    let mut order: Vec<usize> = (0..members.len()).collect();
    order.sort_by(|a, b| {
        min_x(&members[*a])
            .total_cmp(&min_x(&members[*b]))
            .then(a.cmp(b))
    });
    let mut found: Option<Overlap> = None;
    for (k, &i) in order.iter().enumerate() {
        let reach = max_x(&members[i]);
        for &j in &order[k + 1..] {
            let (mi, mj) = (&members[i], &members[j]);
            let tolerance_m = RELATIVE_TOLERANCE * mi.axes.length_m.max(mj.axes.length_m);
            if min_x(mj) > reach + tolerance_m {
                break;
            }
            let Some(length_m) = shared_length(ends(mi), ends(mj), tolerance_m) else {
                continue;
            };
            let (first, second) = (i.min(j), i.max(j));
            let better = found
                .as_ref()
                .is_none_or(|f| (second, first) < (f.second, f.first));
            if better {
                let shared_node = mi.nodes.iter().find(|n| mj.nodes.contains(n)).copied();
                found = Some(Overlap {
                    first,
                    second,
                    shared_node,
                    length_m,
                });
            }
        }
    }
    found
}

/// Length along their common line that segments a and b share, when they are collinear and that
/// length exceeds the tolerance.
fn shared_length(
    (a0, a1): (Vector3<f64>, Vector3<f64>),
    (b0, b1): (Vector3<f64>, Vector3<f64>),
    tolerance_m: f64,
) -> Option<f64> {
    let length_a = (a1 - a0).norm();
    if length_a <= 0.0 {
        return None;
    }
    let axis = (a1 - a0) / length_a;
    let off_axis = |p: Vector3<f64>| {
        let r = p - a0;
        (r - axis * r.dot(&axis)).norm()
    };
    if off_axis(b0) > tolerance_m || off_axis(b1) > tolerance_m {
        return None;
    }
    let (t0, t1) = ((b0 - a0).dot(&axis), (b1 - a0).dot(&axis));
    let shared = t0.max(t1).min(length_a) - t0.min(t1).max(0.0);
    (shared > tolerance_m).then_some(shared)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, 0.0, z)
    }

    #[test]
    fn shared_length_of_collinear_segments() {
        // Hand values: [0, 10] and [6, 14] share 4 m; touching at a point shares nothing.
        let t = 1e-6;
        let s = shared_length((v(0.0, 0.0), v(10.0, 0.0)), (v(6.0, 0.0), v(14.0, 0.0)), t);
        assert!((s.unwrap() - 4.0).abs() < 1e-12);
        assert_eq!(
            shared_length((v(0.0, 0.0), v(10.0, 0.0)), (v(10.0, 0.0), v(12.0, 0.0)), t),
            None
        );
        // The folded pier: 18 -> 6.25 then 6.25 -> 12.5 share 6.25 m.
        let s = shared_length(
            (v(0.0, 18.0), v(0.0, 6.25)),
            (v(0.0, 6.25), v(0.0, 12.5)),
            t,
        );
        assert!((s.unwrap() - 6.25).abs() < 1e-12);
        // Parallel but 1 mm apart, or crossing: no overlap.
        assert_eq!(
            shared_length(
                (v(0.0, 0.0), v(10.0, 0.0)),
                (v(2.0, 0.001), v(8.0, 0.001)),
                t
            ),
            None
        );
        assert_eq!(
            shared_length((v(0.0, 0.0), v(10.0, 0.0)), (v(5.0, -1.0), v(5.0, 1.0)), t),
            None
        );
    }
}
