//! `rotorphase trim CASE [--json]`: the trim state of a vehicle case, or the loads of a fixed-pitch
//! rig case (no trimming, `iterations` 0).

use super::Failure;
use rotorphase::aero::Bemt;
use rotorphase::case::vehicle::{Case, CaseKind};
use rotorphase::trim::{TrimError, TrimResult};
use serde::Serialize;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct TrimArgs {
    /// Case file (TOML), e.g. cases/hexa_forward.toml
    pub case: PathBuf,
    /// Print the result as JSON on stdout
    #[arg(long)]
    pub json: bool,
}

/// The machine-readable result; keys are a contract (issue 3).
#[derive(Debug, Serialize)]
pub struct TrimReport {
    pub pitch_attitude_deg: f64,
    pub collective_deg: Vec<f64>,
    pub thrust_n: Vec<f64>,
    pub torque_nm: Vec<f64>,
    pub power_w: Vec<f64>,
    /// [F_x N, F_z N, M_y N·m]
    pub residual: [f64; 3],
    pub iterations: usize,
    pub converged: bool,
    pub warnings: Vec<String>,
    /// The flight's departure from straight level flight (vehicle cases; absent for rigs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub manoeuvre: Option<ManoeuvreReport>,
}

/// `manoeuvre` of the trim report: what the case asks for and the lateral trim. Straight flight
/// reports a bank and sideslip of 0, load factor 1, no turn and the lateral residual unbalanced.
#[derive(Debug, Serialize)]
pub struct ManoeuvreReport {
    pub flight_path_angle_deg: f64,
    /// Positive right side down, turning right.
    pub bank_angle_deg: f64,
    pub load_factor: f64,
    /// Positive turning right (clockwise seen from above).
    pub turn_rate_deg_s: f64,
    /// null in straight flight
    pub turn_radius_m: Option<f64>,
    /// Positive nose left of the flight path.
    pub sideslip_deg: f64,
    /// Roll of the body from the banked frame, positive right side down (0: not trimmed).
    pub roll_attitude_deg: f64,
    /// x₄: θ₀,k −= x₄·y_k/max|y|, positive raising the right-hand rotors (0: not trimmed).
    pub lateral_collective_deg: f64,
    /// [F_y N, M_x N·m], balanced only in a turn or sideslip.
    pub lateral_residual: [f64; 2],
    /// Whether the lateral degrees of freedom were trimmed (a turn or sideslip).
    pub lateral_trimmed: bool,
}

impl TrimReport {
    /// The report of `case` trimmed to `r`.
    pub fn new(case: &Case, r: &TrimResult) -> Self {
        let mut report = TrimReport::from(r);
        if let CaseKind::Vehicle { flight, .. } = &case.kind {
            let s = &r.state;
            report.manoeuvre = Some(ManoeuvreReport {
                flight_path_angle_deg: flight.flight_path_angle_rad.to_degrees(),
                bank_angle_deg: flight.bank_angle_rad.to_degrees(),
                load_factor: flight.load_factor(),
                turn_rate_deg_s: flight.turn_rate_rad_s().to_degrees(),
                turn_radius_m: flight.turn_radius_m(),
                sideslip_deg: flight.sideslip_rad.to_degrees(),
                roll_attitude_deg: s.roll_attitude_rad.to_degrees(),
                lateral_collective_deg: s.lateral_collective_rad.to_degrees(),
                lateral_residual: s.lateral_residual,
                lateral_trimmed: !flight.is_symmetric(),
            });
        }
        report
    }
}

impl From<&TrimResult> for TrimReport {
    fn from(r: &TrimResult) -> Self {
        let s = &r.state;
        TrimReport {
            pitch_attitude_deg: s.pitch_attitude_rad.to_degrees(),
            collective_deg: s.collective_rad.iter().map(|c| c.to_degrees()).collect(),
            thrust_n: s.rotor_loads.iter().map(|l| l.thrust_n).collect(),
            torque_nm: s.rotor_loads.iter().map(|l| l.torque_nm).collect(),
            power_w: s.rotor_loads.iter().map(|l| l.power_w).collect(),
            residual: s.residual,
            iterations: s.iterations,
            converged: r.converged,
            warnings: r.warnings.iter().map(|w| w.to_string()).collect(),
            manoeuvre: None,
        }
    }
}

pub fn run(args: TrimArgs) -> Result<(), Failure> {
    let case = Case::load(&args.case).map_err(Failure::bad_input)?;
    let model = Bemt { options: case.model };
    let result = case.trim(&model).map_err(|e| match e {
        TrimError::Aero(_) => Failure::other(anyhow::Error::new(e)),
        other => Failure::bad_input(other),
    })?;
    let report = TrimReport::new(&case, &result);
    if args.json {
        let text = serde_json::to_string_pretty(&report).map_err(|e| Failure::other(anyhow::Error::new(e)))?;
        println!("{text}");
    } else {
        print!("{}", table(&case, &report));
    }
    Ok(())
}

fn table(case: &Case, r: &TrimReport) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let kind = match &case.kind {
        CaseKind::Vehicle { flight, .. } if !flight.is_symmetric() => {
            let mut text = format!("trimmed level flight at {:.2} m/s", flight.speed_m_s);
            if flight.bank_angle_rad != 0.0 {
                text += &format!(
                    ", {} turn at bank {:.1} deg",
                    if flight.bank_angle_rad > 0.0 { "right" } else { "left" },
                    flight.bank_angle_rad.to_degrees().abs()
                );
            }
            if flight.sideslip_rad != 0.0 {
                text += &format!(", sideslip {:.1} deg", flight.sideslip_rad.to_degrees());
            }
            text
        }
        CaseKind::Vehicle { flight, .. } if flight.flight_path_angle_rad == 0.0 => {
            format!("trimmed level flight at {:.2} m/s", flight.speed_m_s)
        }
        CaseKind::Vehicle { flight, .. } => format!(
            "trimmed {} at {:.2} m/s, flight-path angle {:.1} deg, {:.2} m/s vertical",
            if flight.flight_path_angle_rad > 0.0 { "climb" } else { "descent" },
            flight.speed_m_s,
            flight.flight_path_angle_rad.to_degrees(),
            flight.climb_rate_m_s().abs()
        ),
        CaseKind::Rig { .. } => "fixed pitch, not trimmed".to_string(),
    };
    let _ = writeln!(out, "{} — {} ({kind})", case.name, case.description);
    let _ = writeln!(out, "pitch attitude   {:>8.2} deg (positive nose up)", r.pitch_attitude_deg);
    let _ = writeln!(
        out,
        "{:>5} {:>4} {:>14} {:>10} {:>11} {:>9}",
        "rotor", "dir", "collective[deg]", "thrust[N]", "torque[N·m]", "power[kW]"
    );
    for (k, rot) in case.rotations().iter().enumerate() {
        let _ = writeln!(
            out,
            "{:>5} {:>4} {:>14.2} {:>10.1} {:>11.2} {:>9.2}",
            k + 1,
            match rot {
                rotorphase::geometry::Rotation::Ccw => "ccw",
                rotorphase::geometry::Rotation::Cw => "cw",
            },
            r.collective_deg[k],
            r.thrust_n[k],
            r.torque_nm[k],
            r.power_w[k] / 1000.0
        );
    }
    let _ = writeln!(
        out,
        "residual         F_x {:.3} N, F_z {:.3} N, M_y {:.3} N·m",
        r.residual[0], r.residual[1], r.residual[2]
    );
    if let (CaseKind::Vehicle { flight, .. }, Some(m)) = (&case.kind, &r.manoeuvre)
        && !flight.is_symmetric()
    {
        if let Some(radius) = m.turn_radius_m {
            let _ = writeln!(
                out,
                "turn             load factor {:.4}, rate {:.2} deg/s, radius {:.1} m",
                m.load_factor, m.turn_rate_deg_s, radius
            );
        }
        let _ = writeln!(
            out,
            "lateral trim     roll attitude {:.3} deg (from the bank, positive right side down), \
             lateral collective {:.3} deg (positive raises the right-hand rotors)",
            m.roll_attitude_deg, m.lateral_collective_deg
        );
        let _ =
            writeln!(out, "lateral residual F_y {:.3} N, M_x {:.3} N·m", m.lateral_residual[0], m.lateral_residual[1]);
    }
    let _ = writeln!(
        out,
        "iterations       {} ({})",
        r.iterations,
        if r.converged { "converged" } else { "NOT converged to tolerance" }
    );
    for w in &r.warnings {
        let _ = writeln!(out, "warning: {w}");
    }
    out
}
