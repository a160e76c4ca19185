//! Numbers over a grid: extremes and mean of levels, sound power through a closed surface.

use crate::acoustics::{Medium, ObserverGrid};
use serde::Serialize;

/// Maximum, minimum and mean (of dB values) of levels over a set of observers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LevelSummary {
    /// Highest level [dB].
    pub max_db: f64,
    /// Lowest level [dB].
    pub min_db: f64,
    /// Arithmetic mean of the levels in dB (not of the mean squares) [dB].
    pub mean_db: f64,
    /// Observer index of the maximum.
    pub argmax: usize,
    /// Observer index of the minimum.
    pub argmin: usize,
}

impl LevelSummary {
    /// Over all `levels_db`; `None` for an empty slice.
    pub fn of(levels_db: &[f64]) -> Option<LevelSummary> {
        let first = *levels_db.first()?;
        let mut s = LevelSummary { max_db: first, min_db: first, mean_db: 0.0, argmax: 0, argmin: 0 };
        for (i, &v) in levels_db.iter().enumerate() {
            if v > s.max_db {
                (s.max_db, s.argmax) = (v, i);
            }
            if v < s.min_db {
                (s.min_db, s.argmin) = (v, i);
            }
        }
        s.mean_db = levels_db.iter().sum::<f64>() / levels_db.len() as f64;
        Some(s)
    }

    /// Over the observers `indices` of `levels_db`; argmax/argmin index into `levels_db`.
    pub fn of_subset(levels_db: &[f64], indices: &[usize]) -> Option<LevelSummary> {
        let picked: Vec<f64> = indices.iter().map(|&i| levels_db[i]).collect();
        LevelSummary::of(&picked).map(|s| LevelSummary { argmax: indices[s.argmax], argmin: indices[s.argmin], ..s })
    }
}

/// Sound power through the panels of a closed grid from far-field intensity I = p²/(ρc) [W];
/// `None` when the grid has no panels.
pub fn sound_power_w(grid: &ObserverGrid, mean_square_pa2: &[f64], medium: Medium) -> Option<f64> {
    grid.integrate(&intensity_w_m2(mean_square_pa2, medium))
}

/// Far-field intensity I = p²/(ρc) at each observer [W/m²].
pub fn intensity_w_m2(mean_square_pa2: &[f64], medium: Medium) -> Vec<f64> {
    let rho_c = medium.density_kg_m3 * medium.speed_of_sound_m_s;
    mean_square_pa2.iter().map(|m| m / rho_c).collect()
}

/// Sound power level difference 10·log10(P/P_ref) [dB].
pub fn delta_pwl_db(power_w: f64, reference_w: f64) -> f64 {
    10.0 * (power_w / reference_w).log10()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::acoustics::HemisphereResolution;

    #[test]
    fn summary_and_subset() {
        let levels = [60.0, 72.0, 55.0, 70.0];
        let s = LevelSummary::of(&levels).unwrap();
        assert_eq!((s.max_db, s.argmax, s.min_db, s.argmin), (72.0, 1, 55.0, 2));
        assert!((s.mean_db - 64.25).abs() < 1e-12);
        let t = LevelSummary::of_subset(&levels, &[0, 3]).unwrap();
        assert_eq!((t.argmax, t.argmin), (3, 0));
    }

    /// A uniform field p² over the hemisphere radiates p²/(ρc)·2πr².
    #[test]
    fn power_of_a_uniform_field() {
        let grid = ObserverGrid::hemisphere(2.0, HemisphereResolution::DEFAULT).unwrap();
        let medium = Medium { density_kg_m3: 1.2, speed_of_sound_m_s: 340.0 };
        let p = sound_power_w(&grid, &vec![0.5; grid.len()], medium).unwrap();
        assert!((p / (0.5 / (1.2 * 340.0) * 2.0 * std::f64::consts::PI * 4.0) - 1.0).abs() < 1e-12);
        assert!(sound_power_w(&ObserverGrid::thesis_ground(), &vec![0.5; 5551], medium).is_none());
    }
}
