//! Colours: the series palette and the colour maps of ground fields.

/// Okabe–Ito colours (colour-blind safe), yellow left out because it vanishes on white.
pub(super) const PALETTE: [&str; 7] = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"];

pub(super) const VIRIDIS: [[u8; 3]; 11] = [
    [0x44, 0x01, 0x54],
    [0x48, 0x24, 0x75],
    [0x41, 0x44, 0x87],
    [0x35, 0x5f, 0x8d],
    [0x2a, 0x78, 0x8e],
    [0x21, 0x91, 0x8c],
    [0x22, 0xa8, 0x84],
    [0x44, 0xbf, 0x70],
    [0x7a, 0xd1, 0x51],
    [0xbd, 0xdf, 0x26],
    [0xfd, 0xe7, 0x25],
];

/// ColorBrewer RdBu reversed: blue for negative, near-white at 0, red for positive.
pub(super) const BLUE_WHITE_RED: [[u8; 3]; 11] = [
    [0x05, 0x30, 0x61],
    [0x21, 0x66, 0xac],
    [0x43, 0x93, 0xc3],
    [0x92, 0xc5, 0xde],
    [0xd1, 0xe5, 0xf0],
    [0xf7, 0xf7, 0xf7],
    [0xfd, 0xdb, 0xc7],
    [0xf4, 0xa5, 0x82],
    [0xd6, 0x60, 0x4d],
    [0xb2, 0x18, 0x2b],
    [0x67, 0x00, 0x1f],
];

pub(crate) fn colormap(t: f64, diverging: bool) -> String {
    let stops = if diverging { &BLUE_WHITE_RED } else { &VIRIDIS };
    let u = t.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
    let k = (u.floor() as usize).min(stops.len() - 2);
    let f = u - k as f64;
    let mix = |c: usize| (f64::from(stops[k][c]) * (1.0 - f) + f64::from(stops[k + 1][c]) * f).round() as u8;
    format!("#{:02x}{:02x}{:02x}", mix(0), mix(1), mix(2))
}
