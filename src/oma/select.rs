//! Automatic selection of the physical modes from the stable poles, after Magalhaes, Cunha &
//! Caetano 2009 (oma.md section 3):
//! 1. the stable poles with a frequency in the band of interest;
//! 2. single-linkage clustering with the distance d_ij = |f_i - f_j| / max(f_i, f_j) +
//!    (1 - MAC_ij), cut at `distance_cut` (the connected components of the graph d_ij <= cut;
//!    pyoma2's "Magalhaes" uses 0.02);
//! 3. in each cluster at most one pole per model order (the one nearest the cluster's median
//!    frequency);
//! 4. clusters with fewer poles than `min_cluster_fraction` of the model orders are spurious;
//! 5. in each kept cluster the poles outside the Tukey fences (1.5 IQR) of its damping are
//!    dropped (spurious damping values; pyoma2's `damp_IQR`);
//! 6. each kept cluster is one mode: its mean frequency and damping, their standard deviations
//!    over the cluster's poles (the spread reported as the mode's uncertainty), and its shape:
//!    the poles' shapes scaled onto the medoid's (least squares), averaged, scaled to the largest
//!    entry.
//!
//! The size test comes before the fences: how many orders see a mode says whether it is
//! physical, the fences only which of its poles' damping to average. The other way round, a mode
//! whose damping agrees to 0.3 % over 17 orders lost the 7 poles outside its near-zero IQR and
//! was dropped as spurious below the 12 of 30 orders (2026-12-25: the Wild Bridge's first
//! lateral mode in a 20 min record).

use faer::c64;

use super::mac::{mac, mpc, normalise_to_largest};
use super::ssi::Pole;
use super::stabilization::MarkedPole;

/// Settings of the automatic selection.
#[derive(Clone, Debug, PartialEq)]
pub struct SelectionParams {
    /// The cut of the single-linkage clustering in the distance d = df/f + (1 - MAC).
    pub distance_cut: f64,
    /// A cluster must hold at least this fraction of the model orders.
    pub min_cluster_fraction: f64,
}

impl Default for SelectionParams {
    fn default() -> Self {
        SelectionParams {
            distance_cut: 0.02,
            min_cluster_fraction: 0.4,
        }
    }
}

/// A mode selected from a cluster of stable poles.
#[derive(Clone, Debug, PartialEq)]
pub struct SelectedMode {
    /// Mean frequency of the cluster's poles, Hz.
    pub frequency_hz: f64,
    /// Their standard deviation, Hz.
    pub frequency_sd_hz: f64,
    /// Mean damping ratio.
    pub damping_ratio: f64,
    /// Its standard deviation.
    pub damping_ratio_sd: f64,
    /// The mode shape at the channels, scaled to its largest entry.
    pub shape: Vec<c64>,
    /// The shape's modal phase collinearity.
    pub mpc: f64,
    /// The poles the mode was averaged over.
    pub poles: usize,
    /// The lowest model order among them.
    pub lowest_order: usize,
}

/// Selects the modes in `[min_hz, max_hz]` from the marked poles of `orders` model orders,
/// lowest frequency first.
pub fn select_modes(
    marked: &[Vec<MarkedPole>],
    orders: usize,
    min_hz: f64,
    max_hz: f64,
    params: &SelectionParams,
) -> Vec<SelectedMode> {
    let stable: Vec<&Pole> = marked
        .iter()
        .flatten()
        .filter(|m| m.stable && (min_hz..=max_hz).contains(&m.pole.frequency_hz))
        .map(|m| &m.pole)
        .collect();
    let min_poles = (params.min_cluster_fraction * orders as f64)
        .ceil()
        .max(2.0) as usize;
    let mut modes: Vec<SelectedMode> = clusters(&stable, params.distance_cut)
        .into_iter()
        .map(|c| one_per_order(&stable, c))
        .filter(|c| c.len() >= min_poles)
        .map(damping_fences)
        .map(|c| mode_of(&c))
        .collect();
    modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    modes
}

/// The pole distance of the clustering.
fn distance(a: &Pole, b: &Pole) -> f64 {
    (a.frequency_hz - b.frequency_hz).abs() / a.frequency_hz.max(b.frequency_hz)
        + (1.0 - mac(&a.shape, &b.shape))
}

/// Connected components of d <= cut (union-find), each a list of pole indices, in order of
/// their first pole.
fn clusters(poles: &[&Pole], cut: f64) -> Vec<Vec<usize>> {
    let mut parent: Vec<usize> = (0..poles.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for i in 0..poles.len() {
        for j in i + 1..poles.len() {
            // Frequencies further apart than the cut cannot be within it.
            let df = (poles[i].frequency_hz - poles[j].frequency_hz).abs()
                / poles[i].frequency_hz.max(poles[j].frequency_hz);
            if df <= cut && distance(poles[i], poles[j]) <= cut {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut index_of_root = vec![usize::MAX; poles.len()];
    for i in 0..poles.len() {
        let r = root(&mut parent, i);
        if index_of_root[r] == usize::MAX {
            index_of_root[r] = groups.len();
            groups.push(Vec::new());
        }
        groups[index_of_root[r]].push(i);
    }
    groups
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// At most one pole per order: the one nearest the cluster's median frequency.
fn one_per_order<'a>(poles: &[&'a Pole], cluster: Vec<usize>) -> Vec<&'a Pole> {
    let f_med = median(cluster.iter().map(|&i| poles[i].frequency_hz).collect());
    let mut best: std::collections::BTreeMap<usize, &Pole> = std::collections::BTreeMap::new();
    for &i in &cluster {
        let p = poles[i];
        let keep = match best.get(&p.order) {
            None => true,
            Some(q) => (p.frequency_hz - f_med).abs() < (q.frequency_hz - f_med).abs(),
        };
        if keep {
            best.insert(p.order, p);
        }
    }
    best.into_values().collect()
}

/// The quantile q of sorted values, linear between order statistics.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let x = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
    sorted[lo] + (x - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Drops the poles whose damping lies outside the Tukey fences of the cluster.
fn damping_fences(cluster: Vec<&Pole>) -> Vec<&Pole> {
    if cluster.len() < 4 {
        return cluster;
    }
    let mut z: Vec<f64> = cluster.iter().map(|p| p.damping_ratio).collect();
    z.sort_by(f64::total_cmp);
    let (q1, q3) = (quantile(&z, 0.25), quantile(&z, 0.75));
    let (lo, hi) = (q1 - 1.5 * (q3 - q1), q3 + 1.5 * (q3 - q1));
    cluster
        .into_iter()
        .filter(|p| (lo..=hi).contains(&p.damping_ratio))
        .collect()
}

fn mean_sd(v: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = v.clone().count() as f64;
    let mean = v.clone().sum::<f64>() / n;
    let var = if n > 1.0 {
        v.map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (mean, var.sqrt())
}

fn mode_of(cluster: &[&Pole]) -> SelectedMode {
    let (frequency_hz, frequency_sd_hz) = mean_sd(cluster.iter().map(|p| p.frequency_hz));
    let (damping_ratio, damping_ratio_sd) = mean_sd(cluster.iter().map(|p| p.damping_ratio));
    // The medoid: the pole with the largest summed MAC to the others.
    let medoid = (0..cluster.len())
        .map(|i| {
            let s: f64 = cluster
                .iter()
                .map(|q| mac(&cluster[i].shape, &q.shape))
                .sum();
            (i, s)
        })
        .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
        .map_or(0, |(i, _)| i);
    let reference = &cluster[medoid].shape;
    let mut sum = vec![c64::new(0.0, 0.0); reference.len()];
    for p in cluster {
        // alpha minimising |alpha s - reference|: (s^H reference) / (s^H s).
        let num: c64 = p
            .shape
            .iter()
            .zip(reference)
            .map(|(s, r)| s.conj() * r)
            .sum();
        let den: f64 = p.shape.iter().map(|s| s.norm_sqr()).sum();
        let alpha = num / den;
        for (acc, s) in sum.iter_mut().zip(&p.shape) {
            *acc += alpha * s;
        }
    }
    let shape = normalise_to_largest(&sum);
    SelectedMode {
        frequency_hz,
        frequency_sd_hz,
        damping_ratio,
        damping_ratio_sd,
        mpc: mpc(&shape),
        shape,
        poles: cluster.len(),
        lowest_order: cluster.iter().map(|p| p.order).min().unwrap_or(0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::oma::stabilization::MarkedPole;

    fn stable(order: usize, frequency_hz: f64, damping_ratio: f64) -> MarkedPole {
        MarkedPole {
            pole: Pole {
                order,
                frequency_hz,
                damping_ratio,
                shape: vec![c64::new(1.0, 0.0), c64::new(0.5, 0.0)],
                mpc: 1.0,
            },
            physical: true,
            frequency_change: None,
            damping_change: None,
            mac_previous: None,
            stable: true,
        }
    }

    /// A mode seen at 17 of 30 orders whose damping agrees to 0.3 % (the Wild Bridge's L1 in a
    /// 20 min record): the Tukey fences of its near-zero IQR drop 7 poles, which must not make
    /// it spurious; the fences still clean the average of a pole 4x off.
    #[test]
    fn a_mode_of_consistent_damping_is_kept_and_its_outlier_dropped() {
        let zetas = [
            0.011708, 0.011704, 0.011703, 0.011701, 0.011683, 0.011683, 0.011685, 0.011681,
            0.011681, 0.011680, 0.011680, 0.011679, 0.011680, 0.011672, 0.011670, 0.011670,
            0.011669,
        ];
        let mut orders: Vec<Vec<MarkedPole>> = (0..30).map(|_| Vec::new()).collect();
        for (k, z) in zetas.iter().enumerate() {
            orders[k + 13].push(stable(2 * (k + 13) + 2, 0.8779, *z));
        }
        let params = SelectionParams::default();
        let modes = select_modes(&orders, 30, 0.5, 5.0, &params);
        assert_eq!(modes.len(), 1, "{modes:?}");
        assert!(
            modes[0].poles < zetas.len(),
            "the fences dropped the far poles"
        );
        // One pole with 4x the damping: outside the fences, out of the average.
        orders[12].push(stable(26, 0.8779, 0.0467));
        let modes = select_modes(&orders, 30, 0.5, 5.0, &params);
        assert_eq!(modes.len(), 1);
        assert!((modes[0].damping_ratio - 0.01168).abs() < 2e-5, "{modes:?}");
        // Seen at 11 orders only: spurious, fences or not.
        let few: Vec<Vec<MarkedPole>> = (0..30)
            .map(|k| {
                if (13..24).contains(&k) {
                    vec![stable(2 * k + 2, 0.8779, zetas[k - 13])]
                } else {
                    Vec::new()
                }
            })
            .collect();
        assert!(select_modes(&few, 30, 0.5, 5.0, &params).is_empty());
    }
}
