//! Sound for people: a pressure record as a 16-bit PCM WAVE file to listen to, its short-time
//! spectra, and an SVG picture of them.
//!
//! Nothing here is physics: the record comes from the acoustic solver, the bytes and pictures go to
//! the caller (a file, an HTTP download). The chart helpers of [`super::svg`] are private to that
//! module, so the spectrogram picture draws its own axes and colour bar in their style.

use super::svg::{cell_edges, colormap, esc, n};
use crate::acoustics::signal::level_db;
use rustfft::{FftPlanner, num_complex::Complex64};
use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::io::{Cursor, Seek, Write};

/// Why a pressure record could not be written as sound.
#[derive(Debug, thiserror::Error)]
pub enum SoundError {
    /// The record has no samples.
    #[error("the pressure record is empty")]
    Empty,
    /// A sample is NaN or infinite.
    #[error("pressure sample {index} is not finite ({value})")]
    NonFinite {
        /// 0-based index of the first such sample.
        index: usize,
        /// Its value [Pa].
        value: f64,
    },
    /// A sample rate of 0 Hz.
    #[error("the sample rate must be positive")]
    SampleRate,
    /// The WAVE encoder failed, or writing to the destination did.
    #[error("writing the WAVE data failed: {0}")]
    Wav(#[from] hound::Error),
}

/// Fraction of full scale the record's peak is written at: headroom so rounding never clips.
const PEAK_FRACTION: f64 = 0.9;

/// A pressure record scaled into 16-bit PCM: returns the scale [Pa per full scale] used.
///
/// Mono, `sample_rate_hz`, sample = round(p / scale · 32767) with scale = peak |p| / 0.9, so the
/// peak sits at 0.9 of full scale and p = sample · scale / 32767 to half a step. An all-zero
/// record is written as silence with scale 1 Pa (any scale reproduces it).
pub fn write_wav<W: Write + Seek>(writer: W, pressure_pa: &[f64], sample_rate_hz: u32) -> Result<f64, SoundError> {
    if pressure_pa.is_empty() {
        return Err(SoundError::Empty);
    }
    if let Some((index, &value)) = pressure_pa.iter().enumerate().find(|(_, p)| !p.is_finite()) {
        return Err(SoundError::NonFinite { index, value });
    }
    if sample_rate_hz == 0 {
        return Err(SoundError::SampleRate);
    }
    let peak = pressure_pa.iter().fold(0.0_f64, |m, p| m.max(p.abs()));
    let scale = if peak > 0.0 { peak / PEAK_FRACTION } else { 1.0 };
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: sample_rate_hz,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut wav = hound::WavWriter::new(writer, spec)?;
    let full_scale = f64::from(i16::MAX);
    for p in pressure_pa {
        // |p| / scale ≤ 0.9, so the rounded value is well inside the i16 range.
        wav.write_sample((p / scale * full_scale).round() as i16)?;
    }
    wav.finalize()?;
    Ok(scale)
}

/// Same, into a Vec<u8> (for HTTP downloads).
pub fn wav_bytes(pressure_pa: &[f64], sample_rate_hz: u32) -> Result<(Vec<u8>, f64), SoundError> {
    let mut out = Cursor::new(Vec::new());
    let scale = write_wav(&mut out, pressure_pa, sample_rate_hz)?;
    Ok((out.into_inner(), scale))
}

/// Short-time spectra of a pressure record.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrogram {
    /// Centre time of each frame from the first sample [s].
    pub times_s: Vec<f64>,
    /// Bin frequencies k·f_s/window, k = 0..=window/2 [Hz].
    pub frequencies_hz: Vec<f64>,
    /// `levels_db[frame][bin]`, dB re 20 µPa; −∞ for a bin with no energy.
    pub levels_db: Vec<Vec<f64>>,
}

/// Short-time spectra (Hann window, `window` samples, 50 % overlap, rustfft) in dB re 20 µPa per
/// bin, as (times_s, frequencies_hz, levels_db[time][freq]).
///
/// Each bin holds the mean-square pressure of the one-sided spectrum corrected for the window's
/// coherent gain, so a steady tone centred on a bin reads its SPL there. Only whole frames are
/// used: a record shorter than `window`, or a `window` under 2, gives no frames.
pub fn spectrogram(pressure_pa: &[f64], sample_rate_hz: f64, window: usize) -> Spectrogram {
    let bins = if window >= 2 { window / 2 + 1 } else { 0 };
    let frequencies_hz = (0..bins).map(|k| k as f64 * sample_rate_hz / window as f64).collect();
    if window < 2 || pressure_pa.len() < window {
        return Spectrogram { times_s: Vec::new(), frequencies_hz, levels_db: Vec::new() };
    }
    // Periodic Hann window, the one whose 50 % overlaps sum to a constant.
    let hann: Vec<f64> = (0..window).map(|n| 0.5 * (1.0 - (TAU * n as f64 / window as f64).cos())).collect();
    let gain: f64 = hann.iter().sum();
    let fft = FftPlanner::new().plan_fft_forward(window);
    let hop = window / 2;
    let frames = (pressure_pa.len() - window) / hop + 1;
    let mut buffer = vec![Complex64::new(0.0, 0.0); window];
    let mut times_s = Vec::with_capacity(frames);
    let mut levels_db = Vec::with_capacity(frames);
    for frame in 0..frames {
        let start = frame * hop;
        for (b, (p, w)) in buffer.iter_mut().zip(pressure_pa[start..start + window].iter().zip(&hann)) {
            *b = Complex64::new(p * w, 0.0);
        }
        fft.process(&mut buffer);
        let levels = (0..bins)
            .map(|k| {
                // Amplitude spectrum, one-sided: DC and Nyquist have no mirror bin to fold in.
                let one_sided = if k == 0 || 2 * k == window { 1.0 } else { 2.0 };
                level_db(one_sided * buffer[k].norm_sqr() / (gain * gain))
            })
            .collect();
        times_s.push((start as f64 + window as f64 / 2.0) / sample_rate_hz);
        levels_db.push(levels);
    }
    Spectrogram { times_s, frequencies_hz, levels_db }
}

/// Most cells drawn along time and along frequency: longer spectrograms are pooled to their
/// maximum level so tones stay visible and the file stays small.
const MAX_COLUMNS: usize = 600;
const MAX_ROWS: usize = 400;

/// An SVG picture of a spectrogram (time on x, frequency on y up to `max_frequency_hz`, colour =
/// level over a `range_db` dynamic range with a legend).
///
/// Drawn in the style of the [`super::svg`] charts, with their viridis map, cell edges and text
/// helpers (fonts and `title`, `cells`, `colour-bar` classes). The colour bar spans
/// the loudest shown level down by `range_db` (at least 1 dB); quieter cells take the darkest
/// colour and cells with no finite level are left blank. Beyond 600 frames or 400 bins, blocks
/// of cells are drawn at their loudest level.
pub fn spectrogram_svg(title: &str, s: &Spectrogram, max_frequency_hz: f64, range_db: f64) -> String {
    let (w, h) = (800.0, 520.0);
    let plot = (80.0, 50.0, 650.0, 450.0);
    let mut out = String::new();
    let _ = write!(
        out,
        r##"<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" fill="#000000">
<title>{t}</title>
<rect width="{w}" height="{h}" fill="#ffffff"/>
<text class="title" x="{cx}" y="30" font-size="17" text-anchor="middle" font-weight="bold">{t}</text>
"##,
        cx = w / 2.0,
        t = esc(title)
    );

    let shown_bins = s.frequencies_hz.iter().take_while(|f| **f <= max_frequency_hz).count();
    let frames = s.times_s.len().min(s.levels_db.len());
    let (col_stride, row_stride) = (frames.div_ceil(MAX_COLUMNS).max(1), shown_bins.div_ceil(MAX_ROWS).max(1));
    let pooled = |i: usize, j: usize| {
        (i..(i + col_stride).min(frames))
            .flat_map(|a| (j..(j + row_stride).min(shown_bins)).map(move |b| (a, b)))
            .filter_map(|(a, b)| s.levels_db[a].get(b).copied())
            .filter(|v| v.is_finite())
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let top = (0..frames)
        .flat_map(|i| s.levels_db[i].iter().take(shown_bins))
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let top = if top.is_finite() { top } else { 0.0 };
    let range = if range_db.is_finite() && range_db >= 1.0 { range_db } else { 1.0 };
    let bottom = top - range;

    let t_edges = cell_edges(&s.times_s[..frames]);
    let f_edges = cell_edges(&s.frequencies_hz[..shown_bins]);
    let (t_lo, t_hi) = span(&t_edges).unwrap_or((0.0, 1.0));
    let (f_lo, f_hi) = span(&f_edges).unwrap_or((0.0, 1.0));
    let (f_lo, f_hi) = (f_lo.max(0.0), if max_frequency_hz.is_finite() { f_hi.min(max_frequency_hz) } else { f_hi });
    let (f_lo, f_hi) = if f_hi > f_lo { (f_lo, f_hi) } else { (0.0, 1.0) };
    let px = |t: f64| plot.0 + (t - t_lo) / (t_hi - t_lo) * (plot.2 - plot.0);
    let py = |f: f64| plot.3 - (f.clamp(f_lo, f_hi) - f_lo) / (f_hi - f_lo) * (plot.3 - plot.1);

    out.push_str(r#"<g class="cells" shape-rendering="crispEdges">"#);
    out.push('\n');
    for i in (0..frames).step_by(col_stride) {
        for j in (0..shown_bins).step_by(row_stride) {
            let level = pooled(i, j);
            if !level.is_finite() {
                continue;
            }
            let (x0, x1) = (px(t_edges[i]), px(t_edges[(i + col_stride).min(frames)]));
            let (y0, y1) = (py(f_edges[(j + row_stride).min(shown_bins)]), py(f_edges[j]));
            let _ = writeln!(
                out,
                r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{}"/>"#,
                n(x0),
                n(y0),
                // A pixel of overlap keeps pixel snapping from opening seams between neighbours.
                n(x1 - x0 + 1.0),
                n(y1 - y0 + 1.0),
                colormap((level - bottom) / range, false)
            );
        }
    }
    out.push_str("</g>\n");
    let _ = writeln!(
        out,
        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#000000"/>"##,
        n(plot.0),
        n(plot.1),
        n(plot.2 - plot.0),
        n(plot.3 - plot.1)
    );
    for t in ticks(t_lo, t_hi, 8.0) {
        let x = n(px(t.0));
        let _ = writeln!(
            out,
            r##"<line x1="{x}" y1="{}" x2="{x}" y2="{}" stroke="#000000"/><text class="tick-label" x="{x}" y="{}" font-size="12" text-anchor="middle">{}</text>"##,
            n(plot.3),
            n(plot.3 + 5.0),
            n(plot.3 + 19.0),
            t.1
        );
    }
    for f in ticks(f_lo, f_hi, 8.0) {
        let y = n(py(f.0));
        let _ = writeln!(
            out,
            r##"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="#000000"/><text class="tick-label" x="{}" y="{}" font-size="12" text-anchor="end">{}</text>"##,
            n(plot.0 - 5.0),
            n(plot.0),
            n(plot.0 - 8.0),
            n(py(f.0) + 4.0),
            f.1
        );
    }
    let _ = writeln!(
        out,
        r#"<text class="axis-label" x="{}" y="{}" font-size="14" text-anchor="middle">time [s]</text>"#,
        n((plot.0 + plot.2) / 2.0),
        n(plot.3 + 42.0)
    );
    let (ax, ay) = (n(plot.0 - 62.0), n((plot.1 + plot.3) / 2.0));
    let _ = writeln!(
        out,
        r#"<text class="axis-label" x="{ax}" y="{ay}" font-size="14" text-anchor="middle" transform="rotate(-90 {ax} {ay})">frequency [Hz]</text>"#
    );

    // Colour bar: the legend of the levels.
    let bar = (plot.2 + 28.0, plot.1, plot.2 + 46.0, plot.3);
    out.push_str(r#"<defs><linearGradient id="spectrogram-colour-bar" x1="0" y1="1" x2="0" y2="0">"#);
    for k in 0..=10 {
        let t = k as f64 / 10.0;
        let _ = write!(out, r#"<stop offset="{}" stop-color="{}"/>"#, n(t), colormap(t, false));
    }
    out.push_str("</linearGradient></defs>\n");
    let _ = writeln!(
        out,
        r##"<rect class="colour-bar" x="{}" y="{}" width="{}" height="{}" fill="url(#spectrogram-colour-bar)" stroke="#000000"/>"##,
        n(bar.0),
        n(bar.1),
        n(bar.2 - bar.0),
        n(bar.3 - bar.1)
    );
    for l in ticks(bottom, top, 8.0) {
        let y = bar.3 - (l.0 - bottom) / range * (bar.3 - bar.1);
        let _ = writeln!(
            out,
            r##"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="#000000"/><text class="tick-label" x="{}" y="{}" font-size="12" text-anchor="start">{}</text>"##,
            n(bar.2),
            n(bar.2 + 4.0),
            n(bar.2 + 7.0),
            n(y + 4.0),
            l.1,
            y = n(y)
        );
    }
    let (lx, ly) = (n(bar.2 + 62.0), n((bar.1 + bar.3) / 2.0));
    let _ = writeln!(
        out,
        r#"<text class="colour-bar-label" x="{lx}" y="{ly}" font-size="14" text-anchor="middle" transform="rotate(-90 {lx} {ly})">level [dB re 20 µPa]</text>"#
    );
    out.push_str("</svg>\n");
    out
}

/// First and last of `e` when both are finite and distinct.
fn span(e: &[f64]) -> Option<(f64, f64)> {
    let (&a, &b) = (e.first()?, e.last()?);
    (a.is_finite() && b.is_finite() && b > a).then_some((a, b))
}

/// Multiples of a 1-2-5 step inside `[lo, hi]`, about `target` intervals, with their labels.
fn ticks(lo: f64, hi: f64, target: f64) -> Vec<(f64, String)> {
    let raw = (hi - lo) / target;
    if !(raw.is_finite() && raw > 0.0) {
        return Vec::new();
    }
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * mag).find(|s| *s >= raw * (1.0 - 1e-9)).unwrap_or(mag);
    let decimals = (-(step.log10() + 1e-9).floor()).max(0.0) as usize;
    let (first, last) = ((lo / step - 1e-9).ceil() as i64, (hi / step + 1e-9).floor() as i64);
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            (v, format!("{v:.decimals$}").replace('-', "\u{2212}"))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::acoustics::signal::tone_spl_db;

    fn tone(amplitude_pa: f64, frequency_hz: f64, rate_hz: f64, n: usize) -> Vec<f64> {
        (0..n).map(|i| amplitude_pa * (TAU * frequency_hz * i as f64 / rate_hz).sin()).collect()
    }

    /// The RIFF/WAVE header by hand (offsets of the canonical 44-byte PCM header), then a hound
    /// read-back: same count, and samples × scale / 32767 equal the input to half a step.
    #[test]
    fn wav_is_16_bit_pcm_mono_and_reads_back_within_half_a_step() {
        let p: Vec<f64> =
            tone(2.5, 440.0, 22050.0, 1000).iter().enumerate().map(|(i, v)| v + 0.01 * i as f64).collect();
        let (bytes, scale) = wav_bytes(&p, 22050).unwrap();
        assert_eq!(&bytes[0..4], b"RIFF");
        assert_eq!(&bytes[8..16], b"WAVEfmt ");
        let u16_at = |o: usize| u16::from_le_bytes([bytes[o], bytes[o + 1]]);
        let u32_at = |o: usize| u32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
        assert_eq!(u32_at(4) as usize, bytes.len() - 8);
        assert_eq!((u16_at(20), u16_at(22), u32_at(24), u16_at(34)), (1, 1, 22050, 16), "PCM, mono, rate, bits");

        let peak = p.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!((scale - peak / 0.9).abs() < 1e-12 * scale);
        let mut reader = hound::WavReader::new(Cursor::new(bytes)).unwrap();
        let spec = reader.spec();
        assert_eq!((spec.channels, spec.sample_rate, spec.bits_per_sample), (1, 22050, 16));
        assert_eq!(spec.sample_format, hound::SampleFormat::Int);
        let back: Vec<i16> = reader.samples::<i16>().map(Result::unwrap).collect();
        assert_eq!(back.len(), p.len());
        let step = scale / 32767.0;
        for (s, v) in back.iter().zip(&p) {
            assert!((f64::from(*s) * step - v).abs() <= 0.5 * step * (1.0 + 1e-12), "{s} vs {v}");
        }
        assert_eq!(back.iter().map(|s| s.unsigned_abs()).max(), Some((0.9 * 32767.0_f64).round() as u16));
    }

    #[test]
    fn write_wav_refuses_empty_and_non_finite_records() {
        let mut sink = Cursor::new(Vec::new());
        assert!(matches!(write_wav(&mut sink, &[], 8000), Err(SoundError::Empty)));
        let bad = [0.0, 1.0, f64::NAN];
        assert!(matches!(write_wav(&mut sink, &bad, 8000), Err(SoundError::NonFinite { index: 2, .. })));
        assert!(matches!(wav_bytes(&[1.0, f64::INFINITY], 8000), Err(SoundError::NonFinite { index: 1, .. })));
        assert!(matches!(wav_bytes(&[1.0], 0), Err(SoundError::SampleRate)));
        let (silence, scale) = wav_bytes(&[0.0; 4], 8000).unwrap();
        assert_eq!(scale, 1.0);
        assert_eq!(silence.len(), 44 + 8);
    }

    /// A 1 kHz tone on bin 32 of a 256-sample window at 8 kHz: every frame peaks there and reads
    /// the tone's SPL to 1e-9 dB (bin-centred, so no scalloping); the Hann leakage is confined to
    /// the neighbouring bins (−6 dB each), the rest is below −100 dB of the peak.
    #[test]
    fn a_tone_peaks_at_its_bin_with_its_level() {
        let (rate, f, a) = (8000.0, 1000.0, 0.2);
        let s = spectrogram(&tone(a, f, rate, 4000), rate, 256);
        assert_eq!(s.frequencies_hz.len(), 129);
        assert_eq!(s.times_s.len(), (4000 - 256) / 128 + 1);
        assert!((s.times_s[0] - 128.0 / rate).abs() < 1e-15);
        for levels in &s.levels_db {
            let peak = (0..levels.len()).max_by(|&i, &j| levels[i].total_cmp(&levels[j])).unwrap();
            assert_eq!(s.frequencies_hz[peak], f);
            assert!((levels[peak] - tone_spl_db(a)).abs() < 1e-9, "{}", levels[peak]);
            assert!((levels[peak] - levels[peak + 1] - 20.0 * 2f64.log10()).abs() < 1e-6);
            assert!(levels.iter().enumerate().all(|(k, l)| k.abs_diff(peak) <= 1 || *l < levels[peak] - 100.0));
        }
        let short = spectrogram(&[1.0; 10], rate, 256);
        assert!(short.times_s.is_empty() && short.levels_db.is_empty());
    }

    #[test]
    fn spectrogram_svg_is_xml_with_title_cells_and_colour_bar() {
        let rate = 8000.0;
        // Off-bin, so leakage gives every bin a finite level.
        let s = spectrogram(&tone(0.2, 1010.0, rate, 8000), rate, 256);
        let title = "Observer 3 <ground> & sky";
        let svg = spectrogram_svg(title, &s, 2000.0, 60.0);
        let doc = roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("not XML: {e}"));
        assert_eq!(doc.root_element().tag_name().namespace(), Some("http://www.w3.org/2000/svg"));
        let text_of = |class: &str| -> Vec<&str> {
            doc.descendants().filter(|n| n.attribute("class") == Some(class)).filter_map(|n| n.text()).collect()
        };
        assert_eq!(text_of("title"), [title]);
        assert_eq!(text_of("colour-bar-label"), ["level [dB re 20 µPa]"]);
        let cells = doc.descendants().find(|n| n.attribute("class") == Some("cells")).unwrap();
        // Bins 0..=64 are at or below 2 kHz.
        assert_eq!(cells.children().filter(|n| n.is_element()).count(), s.times_s.len() * 65);
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        let empty = Spectrogram { times_s: vec![], frequencies_hz: vec![], levels_db: vec![] };
        roxmltree::Document::parse(&spectrogram_svg("empty", &empty, 1000.0, 60.0)).unwrap();
    }

    /// Long records are pooled to at most 600 × 400 cells: 1366 frames × 513 bins in blocks of
    /// 3 × 2, exactly 456 × 257 cells (an off-bin tone leaves no bin without energy).
    #[test]
    fn long_spectrograms_are_pooled() {
        let rate = 8000.0;
        let s = spectrogram(&tone(0.2, 1010.0, rate, 700_000), rate, 1024);
        assert_eq!((s.times_s.len(), s.frequencies_hz.len()), (1366, 513));
        let svg = spectrogram_svg("long", &s, 4000.0, 60.0);
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let cells = doc.descendants().find(|n| n.attribute("class") == Some("cells")).unwrap();
        assert_eq!(cells.children().filter(|n| n.is_element()).count(), 456 * 257);
    }
}
