//! Cracks: the failed and broken bonds of a state, each at its contact point with its normal,
//! area and failure mode, for the crack output (NetCDF, VTK crack surfaces) and the
//! crack-geometry classifier (`validation::crack_mode`).

use super::model::Model;
use super::state::StateView;
use crate::physics::bond::status;
use crate::real::Real;

/// One failed or broken bond.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondCrack {
    /// Bond index in the model.
    pub bond: u32,
    /// Block (body) of the bond's first particle.
    pub block: u32,
    /// Contact point: on the line between the centres, at r_i / (r_i + r_j) of the distance
    /// from particle i \[m\].
    pub position: [f64; 3],
    /// Unit vector from particle i to j: the normal of the crack plane the bond crosses.
    pub normal: [f64; 3],
    /// Bond area \[m^2\].
    pub area: f64,
    /// Status bits (`physics::bond::status`): tension 1, compression 2, shear 4, broken 8.
    pub status: u8,
}

impl BondCrack {
    /// Whether the bond is broken (a crack that opened), not only past its peak.
    pub fn broken(&self) -> bool {
        self.status & status::BROKEN != 0
    }
}

/// The bonds of `s` that failed or broke, in bond order. `model` gives the bonds' classes
/// (their areas); its bond list must be the one the state was built from.
pub fn bond_cracks<T: Real>(s: &StateView<'_, T>, model: &Model) -> Vec<BondCrack> {
    let mut out = Vec::new();
    for (k, st) in s.bond_state.iter().enumerate() {
        if st.status & (status::FAILED | status::BROKEN) == 0 {
            continue;
        }
        let (i, j) = (s.bond_i[k] as usize, s.bond_j[k] as usize);
        let (xi, xj) = (s.x[i].map(|c| c.f64()), s.x[j].map(|c| c.f64()));
        let d = [xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let (ri, rj) = (s.radius[i].f64(), s.radius[j].f64());
        let share = ri / (ri + rj);
        let class = model.bonds[k].2 as usize;
        out.push(BondCrack {
            bond: k as u32,
            block: s.body[i],
            position: [0, 1, 2].map(|a| xi[a] + share * d[a]),
            normal: if len > 0.0 {
                d.map(|c| c / len)
            } else {
                [0.0, 0.0, 1.0]
            },
            area: model.bond_classes[class].area,
            status: st.status,
        });
    }
    out
}

/// Total area of the broken bonds \[m^2\]: the crack surface that opened.
pub fn crack_area(cracks: &[BondCrack]) -> f64 {
    // A fold from +0: `sum` of no floats is -0, which the summary would print as "-0.0000".
    cracks
        .iter()
        .filter(|c| c.broken())
        .fold(0.0, |a, c| a + c.area)
}

/// The fragments of a state: the particles joined by unbroken bonds, as connected components
/// (union-find), their sizes in particles, largest first. Loose particles (no bonds at all)
/// count as fragments of one.
pub fn fragments<T: Real>(s: &StateView<'_, T>) -> Vec<usize> {
    let n = s.x.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for (k, st) in s.bond_state.iter().enumerate() {
        if st.status & status::BROKEN == 0 {
            let (a, b) = (
                root(&mut parent, s.bond_i[k] as usize),
                root(&mut parent, s.bond_j[k] as usize),
            );
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut size = vec![0usize; n];
    for i in 0..n {
        size[root(&mut parent, i)] += 1;
    }
    let mut out: Vec<usize> = size.into_iter().filter(|&c| c > 0).collect();
    out.sort_unstable_by(|a, b| b.cmp(a));
    out
}

#[cfg(test)]
mod tests {
    use super::crack_area;

    #[test]
    fn no_cracks_have_an_area_of_plus_zero() {
        let a = crack_area(&[]);
        assert_eq!(a, 0.0);
        assert!(a.is_sign_positive(), "{a}");
    }
}
