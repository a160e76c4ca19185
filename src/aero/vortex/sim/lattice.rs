//! The bound vortex lattice: each section's newest ring (bound segment, its trailers and the
//! shed segment behind it) and its exact influence on every collocation point.

use super::*;

impl Simulation {
    /// Velocity at every collocation point per unit circulation of every bound ring,
    /// `[point][ring]` with rings indexed like the points.
    pub(super) fn bound_ring_influence(&self, points: &[Vector3<f64>]) -> Vec<Vec<Vector3<f64>>> {
        let ns = self.options.sections;
        let blades = self.blades();
        let delta = vec![1.0; self.rotors()];
        let mut rings: Vec<[SegmentGeometry; 4]> = Vec::with_capacity(points.len());
        for (s, sheet) in self.sheets.iter().enumerate() {
            let k = s / blades;
            let (front, back) = (&sheet.rows[0].x, &sheet.rows[1].x);
            let bound = self.core_m(k, 0.0, &delta);
            let trail = self.core_m(k, 0.5 * self.dt_s, &delta);
            let shed = self.core_m(k, self.dt_s, &delta);
            for j in 0..ns {
                let seg = |a: Vector3<f64>, b: Vector3<f64>, core_m: f64, profile| SegmentGeometry {
                    start_m: a,
                    end_m: b,
                    core_m,
                    profile,
                };
                let outer = if j + 1 == ns { CoreProfile::Vatistas2 } else { CoreProfile::KaufmannScully };
                rings.push([
                    seg(front[j], front[j + 1], bound, CoreProfile::KaufmannScully),
                    seg(front[j + 1], back[j + 1], trail, outer),
                    seg(back[j + 1], back[j], shed, CoreProfile::KaufmannScully),
                    seg(back[j], front[j], trail, CoreProfile::KaufmannScully),
                ]);
            }
        }
        let chi: Vec<f64> = (0..rings.len()).map(|q| self.setups[q / (ns * blades)].rotor.rotation.sign()).collect();
        points
            .par_iter()
            .map(|p| rings.iter().zip(&chi).map(|(r, &c)| r.iter().map(|s| segment_velocity(p, s, c)).sum()).collect())
            .collect()
    }
}
