//! Wake topology: the near-wake sheet, its roll-up into tip and root vortices, the segments of
//! the filament wake with their cores and strengths, and the wake as output.

use super::*;

/// Lamb–Oseen constant α of the Squire core growth r_c² = r₀² + 4αδνζ (Leishman §10.7.4).
pub(super) const LAMB_ALPHA: f64 = 1.25643;

/// One row of wake nodes (root to tip) with the history the time march needs.
#[derive(Debug, Clone, Default)]
pub(super) struct Row {
    /// Positions now [m].
    pub(super) x: Vec<Vector3<f64>>,
    /// Velocities at `x` from the last sweep (empty before the first) [m/s].
    pub(super) u: Vec<Vector3<f64>>,
    /// Velocities one step earlier (None: the row was on the blade).
    pub(super) u_prev: Option<Vec<Vector3<f64>>>,
    /// Positions one step earlier (None: the row was on the blade).
    pub(super) x_prev: Option<Vec<Vector3<f64>>>,
    /// Positions at the start of the current step, while the corrector is pending.
    pub(super) start: Option<Vec<Vector3<f64>>>,
}

impl Row {
    pub(super) fn on_line(x: Vec<Vector3<f64>>) -> Row {
        Row { x, ..Row::default() }
    }

    /// The row rolled up into its root and tip points, history included.
    pub(super) fn rolled(&self, root: &[f64], tip: &[f64]) -> Row {
        let roll = |v: &Vec<Vector3<f64>>| if v.is_empty() { Vec::new() } else { rolled(v, root, tip).to_vec() };
        Row {
            x: roll(&self.x),
            u: roll(&self.u),
            u_prev: self.u_prev.as_ref().map(roll),
            x_prev: self.x_prev.as_ref().map(roll),
            start: self.start.as_ref().map(roll),
        }
    }
}

/// Every node row of every wake, sheet rows then far rows, sheet by sheet (the order of `sweep`).
pub(super) fn rows_mut(sheets: &mut [Sheet]) -> impl Iterator<Item = &mut Row> {
    sheets.iter_mut().flat_map(|s| s.rows.iter_mut().chain(s.far.iter_mut()))
}

/// One blade's wake. The near wake is a sheet: node rows (row 0 on the lifting line, older rows
/// behind) and ring circulations per panel row (row 0 is the current bound circulation, ring `j`
/// between node rows `j` and `j + 1`). Behind it the far wake is rolled up: per row a root and a
/// tip node (the centroids of the inboard and outboard trailed vorticity when the row left the
/// sheet) and one ring holding the peak circulation of the sheet row it replaced, so a tip vortex
/// of Γ_max and a root vortex of −Γ_max trail, with the change of Γ_max in time shed between them
/// (Kelvin holds row by row). Far ring `i` runs from far row `i − 1` (for `i = 0` from the roll-up
/// of the sheet's last row) to far row `i`.
#[derive(Debug, Clone)]
pub(super) struct Sheet {
    pub(super) rows: VecDeque<Row>,
    pub(super) rings: VecDeque<Vec<f64>>,
    pub(super) far: VecDeque<Row>,
    pub(super) far_rings: VecDeque<f64>,
}

/// Roll-up of a sheet row: the outermost peak of the ring circulation and, per node of the row,
/// its weight in the root and in the tip centroid (trailed strength of the sense of that side of
/// the peak; the end nodes when none is trailed).
pub(super) fn rollup_weights(ring: &[f64]) -> (f64, Vec<f64>, Vec<f64>) {
    let ns = ring.len();
    // Betz: the tip vortex gathers the vorticity outboard of the outermost maximum (a twisted
    // blade may carry more circulation at the root, which stays in the root vortex).
    let mut peak = ns - 1;
    while peak > 0 && ring[peak - 1].abs() >= ring[peak].abs() {
        peak -= 1;
    }
    let gamma = ring[peak];
    let sign = if gamma < 0.0 { -1.0 } else { 1.0 };
    let at = |j: isize| if j < 0 || j as usize >= ns { 0.0 } else { ring[j as usize] };
    let mut root = vec![0.0; ns + 1];
    let mut tip = vec![0.0; ns + 1];
    for c in 0..=ns {
        let trailed = sign * (at(c as isize - 1) - at(c as isize));
        if c <= peak {
            root[c] = (-trailed).max(0.0);
        } else {
            tip[c] = trailed.max(0.0);
        }
    }
    for (w, end) in [(&mut root, 0), (&mut tip, ns)] {
        let total: f64 = w.iter().sum();
        if total > 0.0 {
            w.iter_mut().for_each(|v| *v /= total);
        } else {
            w[end] = 1.0;
        }
    }
    (gamma, root, tip)
}

/// The root and tip points of `row` under roll-up weights.
pub(super) fn rolled(row: &[Vector3<f64>], root: &[f64], tip: &[f64]) -> [Vector3<f64>; 2] {
    let centroid = |w: &[f64]| row.iter().zip(w).map(|(x, w)| x * *w).sum::<Vector3<f64>>();
    [centroid(root), centroid(tip)]
}

/// Which wake element a segment is, to compute its strength from the ring circulations.
#[derive(Debug, Clone, Copy)]
pub(super) enum Element {
    /// Spanwise segment at node row `row` between columns `col` and `col + 1`.
    Span { sheet: usize, row: usize, col: usize },
    /// Trailing segment at column `col` between node rows `row` and `row + 1`.
    Trail { sheet: usize, row: usize, col: usize },
    /// Far wake: root-to-tip segment at the roll-up of the sheet's last row.
    FarOpen { sheet: usize },
    /// Far wake: root-to-tip segment at row `row`.
    FarSpan { sheet: usize, row: usize },
    /// Far wake: root (`tip` false) or tip vortex of ring `row`.
    FarTrail { sheet: usize, row: usize, tip: bool },
}

/// What a wake segment is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentKind {
    /// On the lifting line.
    Bound,
    /// Trailed from the line (spanwise change of Γ).
    Trailed,
    /// Shed from the line (change of Γ in time).
    Shed,
}

/// One vortex segment as it stands, for output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WakeSegment {
    /// Start point, body frame [m].
    pub start_m: Vector3<f64>,
    /// End point, body frame [m].
    pub end_m: Vector3<f64>,
    /// Circulation from start to end [m²/s].
    pub circulation_m2_s: f64,
    /// Viscous core radius at the segment's age [m].
    pub core_m: f64,
    /// 0-based rotor index.
    pub rotor: usize,
    /// Bound, trailed or shed.
    pub kind: SegmentKind,
}

impl Simulation {
    /// Vortex segments in the wake and on the blades now.
    pub fn wake_segments(&self) -> usize {
        let ns = self.options.sections;
        let far = |n: usize| if n == 0 { 0 } else { ns + 1 + 2 * n + (n - 1) };
        self.sheets.iter().map(|s| (s.rows.len() - 1) * (2 * ns + 1) + far(s.far.len())).sum()
    }

    /// Core radius of a wake element of age `age_s` on rotor `k` [m] (Squire growth).
    pub(super) fn core_m(&self, k: usize, age_s: f64, delta: &[f64]) -> f64 {
        let r0 = self.lines[k].core0_m;
        (r0 * r0 + 4.0 * LAMB_ALPHA * delta[k] * self.nu_m2_s * age_s).sqrt()
    }

    /// Turbulent-viscosity factor δ = 1 + a₁·Γ_max/ν of every rotor's filament cores
    /// (Bhagwat–Leishman).
    pub(super) fn core_growth(&self) -> Vec<f64> {
        self.core_growth_with(self.options.core_growth_a1)
    }

    /// δ = 1 + a₁·Γ_max/ν of every rotor with the given a₁.
    pub(super) fn core_growth_with(&self, a1: f64) -> Vec<f64> {
        let blades = self.blades();
        (0..self.rotors())
            .map(|k| {
                let g = (0..blades).flat_map(|b| self.gamma[k * blades + b].iter()).fold(0.0f64, |m, v| m.max(v.abs()));
                1.0 + a1 * g / self.nu_m2_s
            })
            .collect()
    }

    /// Every segment of the current wake (geometry and identity), sheet by sheet.
    pub(super) fn segments(&self) -> (Vec<SegmentGeometry>, Vec<Element>) {
        let ns = self.options.sections;
        let blades = self.blades();
        let delta = self.core_growth();
        let mut geometry = Vec::with_capacity(self.wake_segments());
        let mut elements = Vec::with_capacity(self.wake_segments());
        for (s, sheet) in self.sheets.iter().enumerate() {
            let k = s / blades;
            let rows = sheet.rows.len();
            // the spanwise segments of node row `row`
            let spans = |row: usize, geometry: &mut Vec<SegmentGeometry>, elements: &mut Vec<Element>| {
                let (here, core_m) = (&sheet.rows[row].x, self.core_m(k, row as f64 * self.dt_s, &delta));
                for col in 0..ns {
                    let profile = CoreProfile::KaufmannScully;
                    geometry.push(SegmentGeometry { start_m: here[col], end_m: here[col + 1], core_m, profile });
                    elements.push(Element::Span { sheet: s, row, col });
                }
            };
            for row in 0..rows - 1 {
                spans(row, &mut geometry, &mut elements);
                let core_trail = self.core_m(k, (row as f64 + 0.5) * self.dt_s, &delta);
                let (here, next) = (&sheet.rows[row].x, &sheet.rows[row + 1].x);
                for col in 0..=ns {
                    let profile = if col == ns { CoreProfile::Vatistas2 } else { CoreProfile::KaufmannScully };
                    geometry.push(SegmentGeometry {
                        start_m: here[col],
                        end_m: next[col],
                        core_m: core_trail,
                        profile,
                    });
                    elements.push(Element::Trail { sheet: s, row, col });
                }
            }
            if sheet.far.is_empty() {
                continue;
            }
            // The sheet closes on its last row; the far wake opens on that row rolled up.
            let last = rows - 1;
            spans(last, &mut geometry, &mut elements);
            let core_last = self.core_m(k, last as f64 * self.dt_s, &delta);
            let edge = &sheet.rows[last].x;
            let (_, root_w, tip_w) = rollup_weights(&sheet.rings[last - 1]);
            let junction = rolled(edge, &root_w, &tip_w);
            let far: Vec<&[Vector3<f64>]> = sheet.far.iter().map(|r| r.x.as_slice()).collect();
            geometry.push(SegmentGeometry {
                start_m: junction[0],
                end_m: junction[1],
                core_m: core_last,
                profile: CoreProfile::KaufmannScully,
            });
            elements.push(Element::FarOpen { sheet: s });
            for (i, pair) in far.iter().enumerate() {
                let newer = if i == 0 { &junction[..] } else { far[i - 1] };
                let core_trail = self.core_m(k, (last + i) as f64 * self.dt_s + 0.5 * self.dt_s, &delta);
                for (side, tip) in [(0, false), (1, true)] {
                    geometry.push(SegmentGeometry {
                        start_m: newer[side],
                        end_m: pair[side],
                        core_m: core_trail,
                        profile: CoreProfile::Vatistas2,
                    });
                    elements.push(Element::FarTrail { sheet: s, row: i, tip });
                }
                if i + 1 < far.len() {
                    geometry.push(SegmentGeometry {
                        start_m: pair[0],
                        end_m: pair[1],
                        core_m: self.core_m(k, (last + i + 1) as f64 * self.dt_s, &delta),
                        profile: CoreProfile::KaufmannScully,
                    });
                    elements.push(Element::FarSpan { sheet: s, row: i });
                }
            }
        }
        (geometry, elements)
    }

    /// Strength of every element from the ring circulations; the bound rings (row 0) count as zero
    /// when `without_bound`.
    pub(super) fn strengths(&self, elements: &[Element], without_bound: bool) -> Vec<f64> {
        let blades = self.blades();
        let ring = |sheet: usize, row: usize, col: usize| -> f64 {
            if without_bound && row == 0 {
                return 0.0;
            }
            self.sheets[sheet].rings.get(row).map_or(0.0, |r| r[col])
        };
        let far = |sheet: usize, row: usize| self.sheets[sheet].far_rings[row];
        let ns = self.options.sections;
        elements
            .iter()
            .map(|e| match *e {
                Element::Span { sheet, row, col } => {
                    let chi = self.setups[sheet / blades].rotor.rotation.sign();
                    let newer = if row == 0 { 0.0 } else { ring(sheet, row - 1, col) };
                    chi * (ring(sheet, row, col) - newer)
                }
                Element::Trail { sheet, row, col } => {
                    let chi = self.setups[sheet / blades].rotor.rotation.sign();
                    let inner = if col == 0 { 0.0 } else { ring(sheet, row, col - 1) };
                    let outer = if col == ns { 0.0 } else { ring(sheet, row, col) };
                    chi * (inner - outer)
                }
                Element::FarOpen { sheet } => self.setups[sheet / blades].rotor.rotation.sign() * far(sheet, 0),
                Element::FarSpan { sheet, row } => {
                    self.setups[sheet / blades].rotor.rotation.sign() * (far(sheet, row + 1) - far(sheet, row))
                }
                Element::FarTrail { sheet, row, tip } => {
                    let chi = self.setups[sheet / blades].rotor.rotation.sign();
                    if tip { chi * far(sheet, row) } else { -chi * far(sheet, row) }
                }
            })
            .collect()
    }

    /// The tip-vortex path of every blade, `[rotor · blades + blade]`, from the blade tip to the
    /// oldest wake row: the sheet's outermost trailer, then the rolled-up tip vortex [m].
    pub fn tip_vortices(&self) -> Vec<Vec<Vector3<f64>>> {
        let ns = self.options.sections;
        self.sheets
            .iter()
            .map(|s| s.rows.iter().map(|row| row.x[ns]).chain(s.far.iter().map(|row| row.x[1])).collect())
            .collect()
    }

    /// Every bound and wake segment with its circulation, for output.
    pub fn segment_list(&self) -> Vec<WakeSegment> {
        let (geometry, elements) = self.segments();
        let strengths = self.strengths(&elements, false);
        let blades = self.blades();
        geometry
            .iter()
            .zip(&elements)
            .zip(strengths)
            .map(|((g, e), circulation_m2_s)| {
                let (sheet, kind) = match *e {
                    Element::Span { sheet, row, .. } => {
                        (sheet, if row == 0 { SegmentKind::Bound } else { SegmentKind::Shed })
                    }
                    Element::Trail { sheet, .. } | Element::FarTrail { sheet, .. } => (sheet, SegmentKind::Trailed),
                    Element::FarOpen { sheet } | Element::FarSpan { sheet, .. } => (sheet, SegmentKind::Shed),
                };
                WakeSegment {
                    start_m: g.start_m,
                    end_m: g.end_m,
                    circulation_m2_s,
                    core_m: g.core_m,
                    rotor: sheet / blades,
                    kind,
                }
            })
            .collect()
    }
}
