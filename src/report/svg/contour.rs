//! Iso-lines of a gridded field by marching squares, and where their level labels go.

use super::axes::nice_step;

/// Iso-lines of a gridded field at `level` by marching squares, in grid coordinates `(x, y)`.
/// Lines are chained across cells; a closed line repeats its first point at the end. Cells with a
/// non-finite corner value or coordinate are skipped; saddles are resolved by the mean of the four corners.
pub(super) fn iso_lines(xs: &[f64], ys: &[f64], values: &[f64], level: f64) -> Vec<Vec<(f64, f64)>> {
    let (nx, ny) = (xs.len(), ys.len());
    if nx < 2 || ny < 2 || !level.is_finite() {
        return Vec::new();
    }
    let v = |i: usize, j: usize| values.get(i * ny + j).copied().unwrap_or(f64::NAN);
    let n_h = (nx - 1) * ny;
    let h_edge = |i: usize, j: usize| i * ny + j;
    let v_edge = |i: usize, j: usize| n_h + i * (ny - 1) + j;
    let crossing = |e: usize| -> (f64, f64) {
        let ((i0, j0), (i1, j1)) = if e < n_h {
            ((e / ny, e % ny), (e / ny + 1, e % ny))
        } else {
            let k = e - n_h;
            ((k / (ny - 1), k % (ny - 1)), (k / (ny - 1), k % (ny - 1) + 1))
        };
        let (a, b) = (v(i0, j0), v(i1, j1));
        let t = ((level - a) / (b - a)).clamp(0.0, 1.0);
        (xs[i0] + t * (xs[i1] - xs[i0]), ys[j0] + t * (ys[j1] - ys[j0]))
    };

    let mut segments: Vec<(usize, usize)> = Vec::new();
    for i in 0..nx - 1 {
        for j in 0..ny - 1 {
            let c = [v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)];
            let at = [xs[i], xs[i + 1], ys[j], ys[j + 1]];
            if c.iter().chain(&at).any(|x| !x.is_finite()) {
                continue;
            }
            let above = c.map(|x| x >= level);
            // Edges between corners 0-1, 1-2, 3-2, 0-3.
            let e = [h_edge(i, j), v_edge(i + 1, j), h_edge(i, j + 1), v_edge(i, j)];
            let cut = [above[0] != above[1], above[1] != above[2], above[3] != above[2], above[0] != above[3]];
            let crossed: Vec<usize> = (0..4).filter(|&k| cut[k]).collect();
            match crossed.len() {
                2 => segments.push((e[crossed[0]], e[crossed[1]])),
                4 => {
                    let centre_above = c.iter().sum::<f64>() / 4.0 >= level;
                    if centre_above == above[0] {
                        segments.push((e[0], e[1]));
                        segments.push((e[2], e[3]));
                    } else {
                        segments.push((e[3], e[0]));
                        segments.push((e[1], e[2]));
                    }
                }
                _ => {}
            }
        }
    }

    // Every edge touches at most two segments, so the segments form simple chains and cycles.
    let n_edges = n_h + nx * (ny - 1);
    let mut touching = vec![[usize::MAX; 2]; n_edges];
    for (s, &(a, b)) in segments.iter().enumerate() {
        for e in [a, b] {
            let slot = if touching[e][0] == usize::MAX { 0 } else { 1 };
            touching[e][slot] = s;
        }
    }
    let degree = |e: usize| touching[e].iter().filter(|&&s| s != usize::MAX).count();
    let mut used = vec![false; segments.len()];
    let mut lines = Vec::new();
    let walk = |start_seg: usize, start_edge: usize, used: &mut Vec<bool>| {
        let mut line = vec![crossing(start_edge)];
        let (mut seg, mut edge) = (start_seg, start_edge);
        loop {
            used[seg] = true;
            let (a, b) = segments[seg];
            edge = if a == edge { b } else { a };
            line.push(crossing(edge));
            match touching[edge].iter().copied().find(|&s| s != usize::MAX && !used[s]) {
                Some(next) => seg = next,
                None => break,
            }
        }
        line
    };
    for s in 0..segments.len() {
        if used[s] {
            continue;
        }
        let (a, b) = segments[s];
        if degree(a) == 1 {
            lines.push(walk(s, a, &mut used));
        } else if degree(b) == 1 {
            lines.push(walk(s, b, &mut used));
        }
    }
    for s in 0..segments.len() {
        if !used[s] {
            lines.push(walk(s, segments[s].0, &mut used));
        }
    }
    lines
}

/// The smallest gap between distinct contour levels, which sets how many decimals they need.
pub(super) fn level_spacing(levels: &[f64]) -> f64 {
    let mut l: Vec<f64> = levels.iter().copied().filter(|v| v.is_finite()).collect();
    l.sort_by(f64::total_cmp);
    let gap = l.windows(2).map(|w| w[1] - w[0]).filter(|&g| g > 0.0).fold(f64::INFINITY, f64::min);
    if gap.is_finite() {
        nice_step(gap, 1.0)
    } else {
        l.first().map_or(1.0, |v| if *v == 0.0 { 1.0 } else { nice_step(v.abs(), 10.0) })
    }
}

/// The point `fraction` of the way along a polyline and the text angle there (kept upright), if the
/// line is at least `min_len` pixels long.
pub(super) fn label_spot(pts: &[(f64, f64)], min_len: f64, fraction: f64) -> Option<(f64, f64, f64)> {
    let seg_len = |a: (f64, f64), b: (f64, f64)| (b.0 - a.0).hypot(b.1 - a.1);
    let total: f64 = pts.windows(2).map(|w| seg_len(w[0], w[1])).sum();
    if total < min_len {
        return None;
    }
    let mut walked = 0.0;
    for w in pts.windows(2) {
        let l = seg_len(w[0], w[1]);
        if walked + l >= fraction * total && l > 0.0 {
            let t = (fraction * total - walked) / l;
            let (x, y) = (w[0].0 + t * (w[1].0 - w[0].0), w[0].1 + t * (w[1].1 - w[0].1));
            let mut angle = (w[1].1 - w[0].1).atan2(w[1].0 - w[0].0).to_degrees();
            if angle > 90.0 {
                angle -= 180.0;
            } else if angle < -90.0 {
                angle += 180.0;
            }
            return Some((x, y, angle));
        }
        walked += l;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::svg::testing::paraboloid;

    #[test]
    fn marching_squares_closes_a_circle_at_the_right_radius() {
        let h = 0.25;
        let map = paraboloid(41, h);
        for radius in [1.0, 2.0, 3.3] {
            let lines = iso_lines(&map.x_m, &map.y_m, &map.values, radius * radius);
            assert_eq!(lines.len(), 1, "radius {radius}");
            let line = &lines[0];
            assert_eq!(line.first(), line.last(), "closed");
            assert!(line.len() > 8);
            for &(x, y) in line {
                assert!((x.hypot(y) - radius).abs() < h / 2.0, "({x}, {y}) off radius {radius}");
            }
        }
    }

    #[test]
    fn marching_squares_leaves_open_lines_at_the_border_and_skips_nan_cells() {
        let c: Vec<f64> = (0..5).map(f64::from).collect();
        let mut values: Vec<f64> = c.iter().flat_map(|x| c.iter().map(move |_| *x)).collect();
        let lines = iso_lines(&c, &c, &values, 1.5);
        assert_eq!(lines.len(), 1);
        assert_eq!(lines[0].len(), 5);
        assert!(lines[0].iter().all(|&(x, _)| (x - 1.5).abs() < 1e-12));
        values[5 + 2] = f64::NAN;
        assert_eq!(iso_lines(&c, &c, &values, 1.5).len(), 2);
    }
}
