//! Airframe drag for the trim: flat-plate areas of the fuselage and of the booms.
//!
//! The fuselage drag acts at its centre of pressure below the centre of gravity, the boom drag at the
//! centre of the rotor plane (SPEC §3; thesis §3.1.1). Both are parallel to the free stream. Scaling
//! with the vehicle: the fuselage area grows with the rotor count (the weight grows with it), the boom
//! area with the total boom length (rotor count × polygon radius; for ring layouts the sum of the
//! hubs' distances from the centre).
//!
//! # Reference
//! Hoerner, *Fluid-Dynamic Drag* (1965), ch. 1 (equivalent flat-plate area f = C_D·S, D = q·f).

use super::{GeometryError, check_range};

/// Airframe drag as equivalent flat-plate areas: fuselage at its centre of pressure, booms at the
/// rotor-plane centre, both along the free stream.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DragModel {
    /// Equivalent flat-plate area of the fuselage, C_D·S [m²].
    pub fuselage_area_m2: f64,
    /// Depth of the fuselage centre of pressure below the centre of gravity, along body −z [m].
    pub fuselage_cp_below_cg_m: f64,
    /// Equivalent flat-plate area of all booms together, acting at the rotor-plane centre [m²].
    pub boom_area_m2: f64,
}

impl DragModel {
    /// A drag model; rejects areas outside [0, 100] m² and a centre-of-pressure depth outside
    /// [−10, 10] m.
    pub fn new(fuselage_area_m2: f64, fuselage_cp_below_cg_m: f64, boom_area_m2: f64) -> Result<Self, GeometryError> {
        let err = |what, value, range| move || GeometryError::Drag { what, value, range };
        check_range(fuselage_area_m2, 0.0, 100.0, err("fuselage area [m²]", fuselage_area_m2, "[0, 100] m²"))?;
        check_range(
            fuselage_cp_below_cg_m,
            -10.0,
            10.0,
            err("fuselage CP depth [m]", fuselage_cp_below_cg_m, "[-10, 10] m"),
        )?;
        check_range(boom_area_m2, 0.0, 100.0, err("boom area [m²]", boom_area_m2, "[0, 100] m²"))?;
        Ok(DragModel { fuselage_area_m2, fuselage_cp_below_cg_m, boom_area_m2 })
    }

    /// The model scaled to a vehicle: fuselage area = rotors × per-rotor area, boom area = rotors ×
    /// polygon radius × area per metre of boom.
    pub fn scaled(
        rotor_count: usize,
        polygon_radius_m: f64,
        fuselage_area_per_rotor_m2: f64,
        boom_area_per_length_m: f64,
        fuselage_cp_below_cg_m: f64,
    ) -> Result<Self, GeometryError> {
        let n = rotor_count as f64;
        DragModel::new(
            n * fuselage_area_per_rotor_m2,
            fuselage_cp_below_cg_m,
            n * polygon_radius_m * boom_area_per_length_m,
        )
    }

    /// The model scaled to a vehicle of any layout: fuselage area = rotors × per-rotor area, boom
    /// area = total boom length × area per metre of boom (for ring layouts the boom length is
    /// [`super::Vehicle::total_boom_length_m`], one boom from the centre to each hub).
    pub fn with_boom_length(
        rotor_count: usize,
        boom_length_m: f64,
        fuselage_area_per_rotor_m2: f64,
        boom_area_per_length_m: f64,
        fuselage_cp_below_cg_m: f64,
    ) -> Result<Self, GeometryError> {
        DragModel::new(
            rotor_count as f64 * fuselage_area_per_rotor_m2,
            fuselage_cp_below_cg_m,
            boom_length_m * boom_area_per_length_m,
        )
    }

    /// Fuselage and boom drag [N] at dynamic pressure `dynamic_pressure_pa` [Pa].
    pub fn drag_n(&self, dynamic_pressure_pa: f64) -> (f64, f64) {
        (dynamic_pressure_pa * self.fuselage_area_m2, dynamic_pressure_pa * self.boom_area_m2)
    }
}
