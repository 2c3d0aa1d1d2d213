//! Fig. 16: the output the ERROR MINIMIZER chooses for an action on a target (the paper's:
//! "decrease the angle") on a grid of the target's (angle, distance), rendered as two PNG
//! heat maps (tangent and rotation speed; red -100 %, white 0, blue +100 %). The command
//! that draws it for a task's knowledge file is the task's (e.g. `eslas_amaf_fig16` of the
//! CTF task).

use plotters::prelude::*;
use std::path::Path;
use thiserror::Error;

/// Rendering errors.
#[derive(Debug, Error)]
pub enum Fig16Error {
    /// Drawing or writing the PNG failed.
    #[error("fig16: cannot render {path}: {reason}")]
    Render {
        /// File.
        path: String,
        /// Reason.
        reason: String,
    },
    /// The map is empty or ragged.
    #[error("fig16: the output map is empty or not rectangular")]
    Shape,
}

/// The Fig. 16 grid: `n_angle` angles evenly in [-pi, pi] and `n_distance` distances
/// evenly in [0.3, 6] m.
pub fn grid(n_angle: usize, n_distance: usize) -> (Vec<f64>, Vec<f64>) {
    let lin = |n: usize, a: f64, b: f64| -> Vec<f64> {
        (0..n)
            .map(|i| {
                if n > 1 {
                    a + (b - a) * i as f64 / (n - 1) as f64
                } else {
                    a
                }
            })
            .collect()
    };
    (
        lin(n_angle, -std::f64::consts::PI, std::f64::consts::PI),
        lin(n_distance, 0.3, 6.0),
    )
}

/// Colour of an effort in [-100, 100]: red at -100, white at 0, blue at +100.
pub fn effort_color(e: f64) -> RGBColor {
    let x = if e.is_finite() {
        (e / 100.0).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let fade = |v: f64| (255.0 * (1.0 - v.abs())).round() as u8;
    if x < 0.0 {
        RGBColor(255, fade(x), fade(x))
    } else {
        RGBColor(fade(x), fade(x), 255)
    }
}

/// Renders component `dim` of `map` (rows by distance, columns by angle) to `path` as a
/// heat map of `cell_px` pixels per grid cell; distance grows upward, angle to the right.
pub fn render(
    map: &[Vec<Vec<f64>>],
    dim: usize,
    path: &Path,
    cell_px: u32,
) -> Result<(), Fig16Error> {
    let rows = map.len();
    let cols = map.first().map(|r| r.len()).unwrap_or(0);
    if rows == 0
        || cols == 0
        || map
            .iter()
            .any(|r| r.len() != cols || r.iter().any(|u| u.len() <= dim))
    {
        return Err(Fig16Error::Shape);
    }
    let err = |e: String| Fig16Error::Render {
        path: path.display().to_string(),
        reason: e,
    };
    let (w, h) = (cols as u32 * cell_px, rows as u32 * cell_px);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    for (ri, row) in map.iter().enumerate() {
        for (ci, u) in row.iter().enumerate() {
            let x0 = ci as i32 * cell_px as i32;
            let y0 = (rows - 1 - ri) as i32 * cell_px as i32;
            root.draw(&Rectangle::new(
                [(x0, y0), (x0 + cell_px as i32, y0 + cell_px as i32)],
                effort_color(u[dim]).filled(),
            ))
            .map_err(|e| err(e.to_string()))?;
        }
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours() {
        assert_eq!(effort_color(-100.0), RGBColor(255, 0, 0));
        assert_eq!(effort_color(0.0), RGBColor(255, 255, 255));
        assert_eq!(effort_color(100.0), RGBColor(0, 0, 255));
        assert_eq!(effort_color(50.0), RGBColor(128, 128, 255));
    }

    #[test]
    fn renders_png() {
        let dir = tempfile::tempdir().unwrap();
        let map: Vec<Vec<Vec<f64>>> = (0..3)
            .map(|r| {
                (0..4)
                    .map(|c| vec![r as f64 * 50.0 - 50.0, c as f64 * 60.0 - 90.0])
                    .collect()
            })
            .collect();
        let p = dir.path().join("x.png");
        render(&map, 1, &p, 5).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        assert!(matches!(render(&[], 0, &p, 5), Err(Fig16Error::Shape)));
    }
}
