//! Legacy VTK polydata (ASCII) of line segments with per-segment scalars, and of points with
//! per-point vectors and scalars, for ParaView.
//!
//! Pure text formatting: numbers in, a document out; the caller writes it.
//!
//! # Reference
//! Kitware, *The VTK User's Guide* 11th ed. (2010), §19.3 "Simple legacy formats".

use std::fmt::Write as _;

/// `segments` as two-point LINES cells with one value per segment for each of `cell_scalars`
/// (name, values); non-finite coordinates or values are written as 0 so the file stays readable.
pub fn segments(title: &str, segments: &[([f64; 3], [f64; 3])], cell_scalars: &[(&str, Vec<f64>)]) -> String {
    let clean = |v: f64| if v.is_finite() { v } else { 0.0 };
    let mut out = String::new();
    let title: String = title.chars().filter(|c| *c != '\n' && *c != '\r').take(250).collect();
    let _ = writeln!(out, "# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET POLYDATA");
    let _ = writeln!(out, "POINTS {} double", 2 * segments.len());
    for (a, b) in segments {
        let _ = writeln!(
            out,
            "{} {} {}\n{} {} {}",
            clean(a[0]),
            clean(a[1]),
            clean(a[2]),
            clean(b[0]),
            clean(b[1]),
            clean(b[2])
        );
    }
    let _ = writeln!(out, "LINES {} {}", segments.len(), 3 * segments.len());
    for i in 0..segments.len() {
        let _ = writeln!(out, "2 {} {}", 2 * i, 2 * i + 1);
    }
    if !cell_scalars.is_empty() {
        let _ = writeln!(out, "CELL_DATA {}", segments.len());
    }
    for (name, values) in cell_scalars {
        let name: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
        let _ = writeln!(out, "SCALARS {name} double 1\nLOOKUP_TABLE default");
        for i in 0..segments.len() {
            let _ = writeln!(out, "{}", clean(values.get(i).copied().unwrap_or(0.0)));
        }
    }
    out
}

/// `points` as VERTICES cells with one vector per point for each of `point_vectors` and one value
/// per point for each of `point_scalars` (name, values); non-finite numbers are written as 0.
pub fn points(
    title: &str,
    points: &[[f64; 3]],
    point_vectors: &[(&str, Vec<[f64; 3]>)],
    point_scalars: &[(&str, Vec<f64>)],
) -> String {
    let clean = |v: f64| if v.is_finite() { v } else { 0.0 };
    let name_of = |name: &str| -> String {
        name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect()
    };
    let mut out = String::new();
    let title: String = title.chars().filter(|c| *c != '\n' && *c != '\r').take(250).collect();
    let _ = writeln!(out, "# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET POLYDATA");
    let _ = writeln!(out, "POINTS {} double", points.len());
    for p in points {
        let _ = writeln!(out, "{} {} {}", clean(p[0]), clean(p[1]), clean(p[2]));
    }
    let _ = writeln!(out, "VERTICES {} {}", points.len(), 2 * points.len());
    for i in 0..points.len() {
        let _ = writeln!(out, "1 {i}");
    }
    if !point_vectors.is_empty() || !point_scalars.is_empty() {
        let _ = writeln!(out, "POINT_DATA {}", points.len());
    }
    for (name, values) in point_vectors {
        let _ = writeln!(out, "VECTORS {} double", name_of(name));
        for i in 0..points.len() {
            let v = values.get(i).copied().unwrap_or([0.0; 3]);
            let _ = writeln!(out, "{} {} {}", clean(v[0]), clean(v[1]), clean(v[2]));
        }
    }
    for (name, values) in point_scalars {
        let _ = writeln!(out, "SCALARS {} double 1\nLOOKUP_TABLE default", name_of(name));
        for i in 0..points.len() {
            let _ = writeln!(out, "{}", clean(values.get(i).copied().unwrap_or(0.0)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    /// Two points with a vector and a scalar: the counts in the headers match the records.
    #[test]
    fn point_counts_match() {
        let doc = super::points(
            "particles",
            &[[0.0, 0.0, 0.0], [1.0, f64::NAN, 0.0]],
            &[("strength m3/s", vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])],
            &[("core_m", vec![0.1, 0.2])],
        );
        let lines: Vec<&str> = doc.lines().collect();
        assert_eq!(lines[4], "POINTS 2 double");
        assert_eq!(lines[6], "1 0 0");
        assert_eq!(lines[7], "VERTICES 2 4");
        assert_eq!(lines[10], "POINT_DATA 2");
        assert_eq!(lines[11], "VECTORS strength_m3_s double");
        assert_eq!(lines[14], "SCALARS core_m double 1");
        assert_eq!(lines.len(), 18);
    }

    /// Two segments with one scalar: the counts in the headers match the records that follow.
    #[test]
    fn counts_match() {
        let doc = super::segments(
            "wake",
            &[([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]), ([1.0, 0.0, 0.0], [1.0, f64::NAN, 0.0])],
            &[("circulation m2/s", vec![1.5, -2.0])],
        );
        let lines: Vec<&str> = doc.lines().collect();
        assert_eq!(lines[4], "POINTS 4 double");
        assert_eq!(lines[9], "LINES 2 6");
        assert_eq!(lines[10], "2 0 1");
        assert_eq!(lines[12], "CELL_DATA 2");
        assert_eq!(lines[13], "SCALARS circulation_m2_s double 1");
        assert_eq!(&lines[15..], ["1.5", "-2"]);
        assert_eq!(lines[8], "1 0 0");
    }
}
