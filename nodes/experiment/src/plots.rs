//! The evaluation figures as PNG (paper Fig. 13-15), drawn with plotters.

use crate::summary::Summary;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// Error drawing a figure.
#[derive(Debug, thiserror::Error)]
#[error("figure {path}: {message}")]
pub struct PlotError {
    /// Output file.
    pub path: String,
    /// What went wrong.
    pub message: String,
}

fn err(path: &Path, e: impl std::fmt::Display) -> PlotError {
    PlotError {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Registers the embedded DejaVu font as "sans-serif" (no system font library needed).
pub fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded font is valid TrueType; a failure leaves text unrendered, not a crash.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// Colour of the i-th condition.
fn colour(i: usize) -> RGBColor {
    const C: [RGBColor; 6] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
    ];
    C[i % C.len()]
}

fn finite_max(values: impl Iterator<Item = f64>) -> f64 {
    values.filter(|v| v.is_finite()).fold(0.0, f64::max)
}

/// Fig. 13: time per push, mean and 95 % confidence interval, one line per condition.
pub fn fig13_push_time(path: &Path, summaries: &[Summary]) -> Result<(), PlotError> {
    register_fonts();
    let pushes = summaries.iter().map(|s| s.pushes).max().unwrap_or(1).max(1);
    let y_max = finite_max(summaries.iter().flat_map(|s| {
        s.push_time_mean_s
            .iter()
            .zip(&s.push_time_ci95_s)
            .map(|(m, c)| m + c.unwrap_or(0.0))
    }))
    .max(1.0)
        * 1.05;
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption("Fig. 13: time per push (mean, 95% CI)", ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0.5f64..pushes as f64 + 0.5, 0f64..y_max)
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .x_desc("push")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_desc("sim seconds per push")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| err(path, e))?;
    for (i, s) in summaries.iter().enumerate() {
        let c = colour(i);
        let pts: Vec<(f64, f64, f64)> = s
            .push_time_mean_s
            .iter()
            .zip(&s.push_time_ci95_s)
            .enumerate()
            .filter(|(_, (m, _))| m.is_finite())
            .map(|(k, (m, ci))| ((k + 1) as f64, *m, ci.unwrap_or(0.0)))
            .collect();
        let mut band: Vec<(f64, f64)> = pts.iter().map(|&(x, m, ci)| (x, m + ci)).collect();
        band.extend(pts.iter().rev().map(|&(x, m, ci)| (x, (m - ci).max(0.0))));
        chart
            .draw_series(std::iter::once(Polygon::new(band, c.mix(0.2))))
            .map_err(|e| err(path, e))?;
        chart
            .draw_series(LineSeries::new(
                pts.iter().map(|&(x, m, _)| (x, m)),
                c.stroke_width(2),
            ))
            .map_err(|e| err(path, e))?
            .label(format!("{} (n={})", s.condition, s.experiments))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))
}

/// One panel of a learning curve: `y(s)` over `s.series_sim_s` for every summary.
fn curve_panel(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    path: &Path,
    title: &str,
    y_desc: &str,
    summaries: &[Summary],
    y: &dyn Fn(&Summary) -> &Vec<f64>,
) -> Result<(), PlotError> {
    let x_max = finite_max(
        summaries
            .iter()
            .flat_map(|s| s.series_sim_s.iter().copied()),
    )
    .max(1.0);
    let vals = summaries.iter().flat_map(|s| y(s).iter().copied());
    let y_hi = finite_max(vals.clone()).max(1e-9) * 1.05;
    let y_lo = vals.filter(|v| v.is_finite()).fold(0.0, f64::min) * 1.05;
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..x_max, y_lo..y_hi)
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .x_desc("sim seconds")
        .y_desc(y_desc)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(path, e))?;
    for (i, s) in summaries.iter().enumerate() {
        let c = colour(i);
        let pts = s
            .series_sim_s
            .iter()
            .zip(y(s))
            .filter(|(x, v)| x.is_finite() && v.is_finite())
            .map(|(x, v)| (*x, *v));
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(2)))
            .map_err(|e| err(path, e))?
            .label(s.condition.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(|e| err(path, e))
}

/// Fig. 14: experience size and number of abstract regions over sim time (means).
pub fn fig14_experience_regions(path: &Path, summaries: &[Summary]) -> Result<(), PlotError> {
    register_fonts();
    let root = BitMapBackend::new(path, (900, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let panels = root.split_evenly((2, 1));
    curve_panel(
        &panels[0],
        path,
        "Fig. 14a: experience size",
        "interactions",
        summaries,
        &|s| &s.series_experience_mean,
    )?;
    curve_panel(
        &panels[1],
        path,
        "Fig. 14b: abstract regions",
        "regions",
        summaries,
        &|s| &s.series_regions_mean,
    )?;
    root.present().map_err(|e| err(path, e))
}

/// Fig. 15: reward per second over sim time (means).
pub fn fig15_reward_rate(path: &Path, summaries: &[Summary]) -> Result<(), PlotError> {
    register_fonts();
    let root = BitMapBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    curve_panel(
        &root,
        path,
        "Fig. 15: reward per second",
        "reward / s",
        summaries,
        &|s| &s.series_reward_per_s_mean,
    )?;
    root.present().map_err(|e| err(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::summary::{ExperimentResult, PushRecord, SeriesPoint};

    #[test]
    fn figures_render_to_png() {
        let results: Vec<ExperimentResult> = (0..3)
            .map(|e| ExperimentResult {
                experiment: e,
                seed: e as u64,
                pushes: (1..=5)
                    .map(|p| PushRecord {
                        experiment: e,
                        seed: e as u64,
                        push: p,
                        push_time_s: 100.0 / p as f64 + e as f64,
                        delivered: true,
                        sim_end_s: 0.0,
                        regions: p,
                        experience: 10 * p,
                        reward: 1.0,
                    })
                    .collect(),
                series: (0..10)
                    .map(|k| SeriesPoint {
                        sim_s: k as f64 * 10.0,
                        regions: k,
                        experience: 5 * k,
                        reward_per_s: k as f64 * 0.1 - 0.2,
                    })
                    .collect(),
                sim_s: 100.0,
            })
            .collect();
        let s = Summary::from_results("learning", 0, 5, &results, 1.0);
        let dir = std::env::temp_dir().join(format!("eslas_plots_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (name, f) in [
            (
                "f13.png",
                fig13_push_time as fn(&Path, &[Summary]) -> Result<(), PlotError>,
            ),
            ("f14.png", fig14_experience_regions),
            ("f15.png", fig15_reward_rate),
        ] {
            let p = dir.join(name);
            f(&p, std::slice::from_ref(&s)).unwrap();
            let bytes = std::fs::read(&p).unwrap();
            assert_eq!(&bytes[1..4], b"PNG", "{name}");
            assert!(bytes.len() > 5_000, "{name} too small to hold a chart");
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
