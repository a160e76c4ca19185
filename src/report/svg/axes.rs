//! Chart axes: scales, data-to-pixel mapping, ranges, and 1-2-5 or decade ticks.

use super::document::{MAX_PIXEL, text_width};

/// How an axis places its values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Proportionally, with 1-2-5 ticks.
    Linear,
    /// Decades; only positive values are drawn.
    Log10,
}

/// A chart axis. `label` carries the unit, e.g. `"frequency [Hz]"`; `range: None` fits the data
/// and widens it to round tick values.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Axis title with its unit in brackets.
    pub label: String,
    /// Linear or decades.
    pub scale: Scale,
    /// The range shown, `(lo, hi)` in either order; it is used unless a bound is not finite (or
    /// not positive on a log axis), and then the data's range is.
    pub range: Option<(f64, f64)>,
}

impl Axis {
    /// A linear axis titled `label`, its range fitted to the data.
    pub fn linear(label: impl Into<String>) -> Self {
        Self { label: label.into(), scale: Scale::Linear, range: None }
    }

    /// A decade axis titled `label`, its range fitted to whole decades of the data.
    pub fn log10(label: impl Into<String>) -> Self {
        Self { label: label.into(), scale: Scale::Log10, range: None }
    }

    /// The same axis showing `lo` to `hi` (either order) instead of the data's range.
    pub fn with_range(self, lo: f64, hi: f64) -> Self {
        Self { range: Some((lo, hi)), ..self }
    }
}

/// Data value to pixel along one axis; `None` for values the scale cannot show.
pub(super) struct Mapper {
    log: bool,
    lo: f64,
    hi: f64,
    p_lo: f64,
    p_hi: f64,
}

impl Mapper {
    pub(super) fn new(scale: Scale, lo: f64, hi: f64, p_lo: f64, p_hi: f64) -> Self {
        let log = scale == Scale::Log10;
        if log { Self { log, lo: lo.log10(), hi: hi.log10(), p_lo, p_hi } } else { Self { log, lo, hi, p_lo, p_hi } }
    }

    pub(super) fn px(&self, v: f64) -> Option<f64> {
        let v = if self.log { if v > 0.0 { v.log10() } else { return None } } else { v };
        if !v.is_finite() {
            return None;
        }
        let p = self.p_lo + (v - self.lo) / (self.hi - self.lo) * (self.p_hi - self.p_lo);
        Some(p.clamp(-MAX_PIXEL, MAX_PIXEL))
    }
}

/// The axis range: the user's if usable, else the data's widened to whole ticks (whole decades on
/// a log axis). `low_margin` leaves room under the smallest value so its stem stays visible.
pub(super) fn axis_range(axis: &Axis, data: impl Iterator<Item = f64>, low_margin: bool) -> (f64, f64) {
    let log = axis.scale == Scale::Log10;
    // Values beyond these bounds are clamped so that the span and its ticks stay finite.
    let (min, max) = if log { (1e-300, 1e300) } else { (-1e300, 1e300) };
    let usable = |v: f64| v.is_finite() && (!log || v > 0.0);
    let data = data.filter(|&v| usable(v)).map(|v| v.clamp(min, max));
    if let Some((a, b)) = axis.range
        && usable(a)
        && usable(b)
    {
        return padded((a.min(b).clamp(min, max), a.max(b).clamp(min, max)), log);
    }
    let Some((lo, hi)) = min_max(data) else {
        return if log { (1.0, 10.0) } else { (0.0, 1.0) };
    };
    let (lo, hi) = padded((lo, hi), log);
    if log {
        let lo = if low_margin { lo / 10f64.powf(0.1 * (hi / lo).log10().max(1.0)) } else { lo };
        (10f64.powf((lo.log10() + 1e-9).floor()), 10f64.powf((hi.log10() - 1e-9).ceil()))
    } else {
        let lo = if low_margin { lo - 0.05 * (hi - lo) } else { lo };
        let step = nice_step(hi - lo, 8.0);
        ((lo / step + 1e-9).floor() * step, (hi / step - 1e-9).ceil() * step)
    }
}

/// Widens an empty range: ±10 % about a value, ±1 about (nearly) zero, half a decade on log axes.
/// The result is finite with `lo < hi`.
pub(super) fn padded((lo, hi): (f64, f64), log: bool) -> (f64, f64) {
    // Keeps `hi - lo` finite for data near the ends of the f64 range.
    let (lo, hi) = (lo.clamp(-1e300, 1e300), hi.clamp(-1e300, 1e300));
    if hi > lo {
        (lo, hi)
    } else if log {
        (lo / 10f64.sqrt(), lo * 10f64.sqrt())
    } else if lo.abs() > 1e-200 {
        (lo - 0.1 * lo.abs(), lo + 0.1 * lo.abs())
    } else {
        (lo - 1.0, lo + 1.0)
    }
}

pub(super) fn finite_pair((a, b): (f64, f64)) -> Option<(f64, f64)> {
    (a.is_finite() && b.is_finite()).then(|| (a.min(b), a.max(b)))
}

pub(super) fn min_max(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.filter(|v| v.is_finite()).fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// A tick label: a plain number, or a power of ten written with a superscript exponent.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum TickLabel {
    Plain(String),
    Pow10(i32),
}

impl TickLabel {
    pub(super) fn text(&self) -> String {
        match self {
            TickLabel::Plain(s) => s.clone(),
            TickLabel::Pow10(k) => format!("1e{k}"),
        }
    }

    pub(super) fn width(&self, size: f64) -> f64 {
        match self {
            TickLabel::Plain(s) => text_width(s, size),
            TickLabel::Pow10(k) => text_width("10", size) + text_width(&k.to_string(), 0.75 * size),
        }
    }
}

pub(super) struct Tick {
    pub(super) value: f64,
    pub(super) label: TickLabel,
    /// Major ticks get a darker grid line.
    pub(super) major: bool,
    pub(super) labelled: bool,
}

pub(super) fn ticks(scale: Scale, lo: f64, hi: f64, target: f64) -> Vec<Tick> {
    match scale {
        Scale::Linear => linear_ticks(lo, hi, target),
        Scale::Log10 => log_ticks(lo, hi, target),
    }
}

/// Multiples of a 1-2-5 step inside `[lo, hi]`, about `target` of them.
pub(super) fn linear_ticks(lo: f64, hi: f64, target: f64) -> Vec<Tick> {
    let step = nice_step(hi - lo, target);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last)
        .take(200)
        .map(|k| {
            let value = k as f64 * step;
            Tick { value, label: TickLabel::Plain(tick_text(value, step)), major: true, labelled: true }
        })
        .collect()
}

/// Decades (every n-th when there are many), with 2…9 minor lines; when fewer than three decades
/// show, 2 and 5 are labelled too, and all minors when no decade shows. Decades are all plain
/// numbers or, when any is very large or small, all powers of ten.
fn log_ticks(lo: f64, hi: f64, target: f64) -> Vec<Tick> {
    let (d0, d1) = ((lo.log10() + 1e-9).floor() as i32, (hi.log10() - 1e-9).ceil() as i32);
    let stride = (f64::from(d1 - d0) / target).ceil().max(1.0) as i32;
    let inside = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let shown: Vec<i32> = (d0..=d1).filter(|d| d.rem_euclid(stride) == 0 && inside(10f64.powi(*d))).collect();
    let powers = shown.iter().any(|d| !(-3..=4).contains(d));
    let mut out = Vec::new();
    for d in d0..=d1 {
        let decade = 10f64.powi(d);
        if shown.contains(&d) {
            let label = if powers { TickLabel::Pow10(d) } else { TickLabel::Plain(tick_text(decade, decade)) };
            out.push(Tick { value: decade, label, major: true, labelled: true });
        }
        if stride == 1 {
            for m in 2..=9 {
                let value = f64::from(m) * decade;
                if inside(value) {
                    let labelled = shown.is_empty() || (shown.len() < 3 && !powers && (m == 2 || m == 5));
                    let label = TickLabel::Plain(tick_text(value, decade));
                    out.push(Tick { value, label, major: false, labelled });
                }
            }
        }
    }
    out
}

/// A step of 1, 2 or 5 times a power of ten giving about `target` intervals over `span`.
pub(super) fn nice_step(span: f64, target: f64) -> f64 {
    let raw = (span / target.max(1.0)).abs();
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let m = if f <= 1.0 + 1e-9 {
        1.0
    } else if f <= 2.0 + 1e-9 {
        2.0
    } else if f <= 5.0 + 1e-9 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// `v` written with the decimals a tick `step` needs; exponent form for very large or small
/// magnitudes; a true minus sign.
pub(super) fn tick_text(v: f64, step: f64) -> String {
    if v.abs() < step * 1e-6 {
        return "0".to_string();
    }
    let s = if v.abs() >= 1e6 || step < 1e-4 {
        // The fewest mantissa digits that still tell this tick from its neighbours.
        (0..16)
            .map(|d| format!("{v:.d$e}"))
            .find(|t| t.parse::<f64>().is_ok_and(|back| (back - v).abs() < 1e-6 * step))
            .unwrap_or_else(|| format!("{v:e}"))
    } else {
        let decimals = (-(step.log10() + 1e-9).floor()).max(0.0) as usize;
        format!("{v:.decimals$}")
    };
    s.replace('-', "\u{2212}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_one_two_five() {
        let check = |lo: f64, hi: f64, target: f64, expected: &[&str]| {
            let got: Vec<String> = linear_ticks(lo, hi, target).iter().map(|t| t.label.text()).collect();
            assert_eq!(got, expected, "[{lo}, {hi}]");
        };
        check(0.0, 1.0, 5.0, &["0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        check(-3.0, 7.0, 5.0, &["\u{2212}2", "0", "2", "4", "6"]);
        check(40.0, 80.0, 4.0, &["40", "50", "60", "70", "80"]);
        check(0.0, 3.0e6, 3.0, &["0", "1e6", "2e6", "3e6"]);
        check(1.0e7, 2.0e7, 2.0, &["1e7", "1.5e7", "2e7"]);
        let log: Vec<TickLabel> =
            log_ticks(20.0, 20000.0, 8.0).into_iter().filter(|t| t.labelled).map(|t| t.label).collect();
        assert_eq!(log[0], TickLabel::Plain("100".into()));
        assert_eq!(log.len(), 3);
        let tiny: Vec<TickLabel> =
            log_ticks(1e-6, 1e-3, 8.0).into_iter().filter(|t| t.major).map(|t| t.label).collect();
        assert_eq!(tiny, [TickLabel::Pow10(-6), TickLabel::Pow10(-5), TickLabel::Pow10(-4), TickLabel::Pow10(-3)]);
        assert_eq!(axis_range(&Axis::linear("x"), [0.3, 9.2].into_iter(), false), (0.0, 10.0));
    }
}
