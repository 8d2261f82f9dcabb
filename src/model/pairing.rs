//! Which mode of one model of a bridge is which mode of another (a swept pier height, a
//! calibrated stiffness): the modal assurance criterion on the translations of the nodes both
//! models have, matched by node id, and a one-to-one pairing by descending MAC.
//!
//! MAC(a, b) = (a . b)^2 / ((a . a)(b . b)) over the translations ux, uy, uz of the common nodes
//! (rotations are left out: their unit is not a length, and a frame's rotations follow its
//! translations). 1 for the same shape at any scale or sign, 0 for orthogonal ones.

use std::collections::BTreeMap;

use super::assembly::FeModel;
use super::bridge::Bridge;
use super::modal::Modes;

/// The translations of each mode on each node, by node id: `[mode][node id] = [ux, uy, uz]`.
#[derive(Clone, Debug, PartialEq)]
pub struct NodeTranslations {
    modes: Vec<BTreeMap<String, [f64; 3]>>,
}

impl NodeTranslations {
    /// The translations of `modes` of `model` (built from `bridge`).
    pub fn new(bridge: &Bridge, model: &FeModel, modes: &Modes) -> NodeTranslations {
        let modes = super::export::node_shapes(model, modes)
            .into_iter()
            .map(|shape| {
                bridge
                    .nodes
                    .iter()
                    .zip(shape)
                    .map(|(n, s)| (n.id.clone(), [s[0], s[1], s[2]]))
                    .collect()
            })
            .collect();
        NodeTranslations { modes }
    }

    /// How many modes.
    pub fn len(&self) -> usize {
        self.modes.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.modes.is_empty()
    }

    /// MAC of mode `i` of `self` with mode `j` of `other`, over the nodes both have (0 when
    /// they share none, or either shape is zero there).
    pub fn mac(&self, i: usize, other: &NodeTranslations, j: usize) -> f64 {
        let (a, b) = (&self.modes[i], &other.modes[j]);
        let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
        for (id, u) in a {
            if let Some(v) = b.get(id) {
                for d in 0..3 {
                    ab += u[d] * v[d];
                    aa += u[d] * u[d];
                    bb += v[d] * v[d];
                }
            }
        }
        if aa > 0.0 && bb > 0.0 {
            ab * ab / (aa * bb)
        } else {
            0.0
        }
    }

    /// Each mode of `self` paired with a mode of `reference`, one to one: the pairs taken by
    /// descending MAC (ties by the lower indices), a pair only at `min_mac` or above. Entry `i`
    /// is `(reference mode, MAC)` or `None`.
    pub fn pair_with(
        &self,
        reference: &NodeTranslations,
        min_mac: f64,
    ) -> Vec<Option<(usize, f64)>> {
        let mut candidates: Vec<(f64, usize, usize)> = (0..self.len())
            .flat_map(|i| (0..reference.len()).map(move |j| (i, j)))
            .map(|(i, j)| (self.mac(i, reference, j), i, j))
            .filter(|(m, _, _)| *m >= min_mac)
            .collect();
        candidates.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut pairs = vec![None; self.len()];
        let mut taken = vec![false; reference.len()];
        for (m, i, j) in candidates {
            if pairs[i].is_none() && !taken[j] {
                pairs[i] = Some((j, m));
                taken[j] = true;
            }
        }
        pairs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn translations(modes: &[&[(&str, [f64; 3])]]) -> NodeTranslations {
        NodeTranslations {
            modes: modes
                .iter()
                .map(|m| m.iter().map(|(id, u)| (id.to_string(), *u)).collect())
                .collect(),
        }
    }

    #[test]
    fn mac_is_one_for_a_scaled_copy_and_zero_for_an_orthogonal_shape() {
        let a = translations(&[&[("a", [1.0, 0.0, 0.0]), ("b", [0.0, 2.0, 0.0])]]);
        let b = translations(&[
            &[("a", [-3.0, 0.0, 0.0]), ("b", [0.0, -6.0, 0.0])],
            &[("a", [0.0, 0.0, 1.0]), ("b", [0.0, 0.0, 5.0])],
        ]);
        assert!((a.mac(0, &b, 0) - 1.0).abs() < 1e-15);
        assert_eq!(a.mac(0, &b, 1), 0.0);
    }

    #[test]
    fn mac_uses_only_the_nodes_both_have() {
        // Node c exists only in the second model; on a and b the shapes are equal.
        let a = translations(&[&[("a", [1.0, 0.0, 0.0]), ("b", [0.0, 1.0, 0.0])]]);
        let b = translations(&[&[
            ("a", [1.0, 0.0, 0.0]),
            ("b", [0.0, 1.0, 0.0]),
            ("c", [9.0, 9.0, 9.0]),
        ]]);
        assert!((a.mac(0, &b, 0) - 1.0).abs() < 1e-15);
        let none = translations(&[&[("z", [1.0, 0.0, 0.0])]]);
        assert_eq!(a.mac(0, &none, 0), 0.0);
    }

    #[test]
    fn swapped_modes_pair_by_shape_not_by_order() {
        let x = [("a", [1.0, 0.0, 0.0])];
        let y = [("a", [0.0, 1.0, 0.1])];
        let reference = translations(&[&x, &y]);
        let swapped = translations(&[&y, &x, &[("a", [0.0, 0.0, 1.0])]]);
        let pairs = swapped.pair_with(&reference, 0.5);
        assert_eq!(pairs[0].map(|p| p.0), Some(1));
        assert_eq!(pairs[1].map(|p| p.0), Some(0));
        // The third mode is close to y (MAC 0.0099 < 0.5) and y is taken: unpaired.
        assert_eq!(pairs[2], None);
    }
}
