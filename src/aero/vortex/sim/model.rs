//! The full simulation as a `RotorModel`: one isolated rotor, run to periodicity.

use super::*;

/// The full simulation as a `RotorModel`: one isolated rotor at the hub, impulsively started and
/// run to periodicity (or its budget, then with a warning). Slow; for trims that want it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VortexModel {
    /// Settings of every simulation it runs.
    pub options: VortexOptions,
}

impl RotorModel for VortexModel {
    fn solve(&self, rotor: &Rotor, op: &OperatingPoint) -> Result<BladeLoads, AeroError> {
        let setup = RotorSetup { rotor: rotor.clone(), hub_m: Vector3::zeros(), phase_rad: 0.0 };
        let to_aero = |e: VortexError| match e {
            VortexError::Aero(a) => a,
            VortexError::Options { what, value, range } => AeroError::Options { what, value, range },
            other => AeroError::Simulation(other.to_string()),
        };
        let mut sim = Simulation::new(vec![setup], op.air, free_stream(op), self.options).map_err(to_aero)?;
        let outcome = sim.run(&|_, _| {}).map_err(to_aero)?;
        let mut loads = outcome.rotors[0].loads.clone();
        if let SimulationEnd::Budget { revolutions, change } | SimulationEnd::Stopped { revolutions, change } =
            outcome.termination
        {
            loads.warnings.push(AeroWarning::NotPeriodic { revolutions, change });
        }
        Ok(loads)
    }
}
