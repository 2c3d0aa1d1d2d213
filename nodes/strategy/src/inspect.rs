//! Inspection of a saved state: a text table of every drive's regions (size, mean and
//! range of the raw start states per dimension, V, greedy action, Q of every action)
//! and, optionally, a PNG scatter of the stored start states of two dimensions coloured
//! by the greedy action of their region.

use crate::core::StrategyCore;
use std::fmt::Write;
use thiserror::Error;

/// Error of the inspection.
#[derive(Debug, Error)]
pub enum InspectError {
    /// Plotting failed.
    #[error("plot `{path}`: {reason}")]
    Plot {
        /// Output file.
        path: String,
        /// Why.
        reason: String,
    },
    /// A dimension index is out of range.
    #[error("dimension {0} out of range")]
    Dim(usize),
}

/// The text table of regions and policy.
pub fn table(core: &StrategyCore) -> String {
    let mut s = String::new();
    let spec = core.state_spec();
    let avail = core.available();
    let names: Vec<String> = spec
        .dims()
        .iter()
        .map(|d| format!("{}.{}", d.object, d.property))
        .collect();
    let _ = writeln!(
        s,
        "actions: {}",
        core.actions()
            .iter()
            .map(|a| format!(
                "{}{}",
                a.skill_id,
                if a.available { "" } else { " (unavailable)" }
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for (drive, st) in core.strategies() {
        let _ = writeln!(
            s,
            "\ndrive `{drive}`: {} regions, {} interactions, counts {:?}",
            st.regions().region_count(),
            st.experience_len(),
            st.counts()
        );
        let _ = write!(
            s,
            "{:>6} {:>6} {:>10} {:>12}",
            "region", "points", "V", "policy"
        );
        for n in &names {
            let _ = write!(s, " {:>24}", format!("{n} mean [min,max]"));
        }
        let _ = writeln!(s, "  Q per action");
        for r in st.regions().region_ids() {
            let m = st
                .regions()
                .members(r)
                .map(|m| m.iter().copied().collect::<Vec<_>>())
                .unwrap_or_default();
            let pts: Vec<Vec<f64>> = m
                .iter()
                .filter_map(|id| st.regions().coords(*id))
                .map(|c| spec.unscale(c))
                .collect();
            let pi = st
                .greedy(r, &avail)
                .and_then(|a| core.actions().get(a as usize))
                .map_or("-".to_string(), |a| a.skill_id.clone());
            let _ = write!(
                s,
                "{:>6} {:>6} {:>10.3} {:>12}",
                r,
                pts.len(),
                st.value(r),
                pi
            );
            for d in 0..spec.len() {
                let xs: Vec<f64> = pts.iter().map(|p| p[d]).collect();
                if xs.is_empty() {
                    let _ = write!(s, " {:>24}", "-");
                } else {
                    let mean = xs.iter().sum::<f64>() / xs.len() as f64;
                    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    let _ = write!(s, " {:>24}", format!("{mean:.2} [{lo:.2},{hi:.2}]"));
                }
            }
            let q: Vec<String> = st
                .q_values(r, &avail)
                .iter()
                .map(|(a, q)| {
                    format!(
                        "{}={q:.2}(n={})",
                        core.actions()
                            .get(*a as usize)
                            .map_or("?", |x| x.skill_id.as_str()),
                        st.model().n(r, *a)
                    )
                })
                .collect();
            let _ = writeln!(s, "  {}", q.join(" "));
        }
    }
    s
}

/// PNG scatter of the stored start states of dimensions `dx`, `dy` of `drive`, each point
/// coloured by its region's greedy action (no text: needs no font).
pub fn plot(
    core: &StrategyCore,
    drive: &str,
    dx: usize,
    dy: usize,
    path: &str,
) -> Result<(), InspectError> {
    use plotters::prelude::*;
    let spec = core.state_spec();
    if dx >= spec.len() {
        return Err(InspectError::Dim(dx));
    }
    if dy >= spec.len() {
        return Err(InspectError::Dim(dy));
    }
    let perr = |e: String| InspectError::Plot {
        path: path.to_string(),
        reason: e,
    };
    let Some(st) = core.strategy(drive) else {
        return Err(perr(format!("no drive `{drive}`")));
    };
    let avail = core.available();
    let palette = [RED, BLUE, GREEN, MAGENTA, CYAN, BLACK, YELLOW];
    let mut pts = Vec::new();
    for r in st.regions().region_ids() {
        let a = st.greedy(r, &avail).unwrap_or(0) as usize;
        for id in st.regions().members(r).into_iter().flatten() {
            if let Some(c) = st.regions().coords(*id) {
                let raw = spec.unscale(c);
                pts.push((raw[dx], raw[dy], palette[a % palette.len()]));
            }
        }
    }
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y, _) in &pts {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    if pts.is_empty() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |a: f64, b: f64| {
        if (b - a).abs() < 1e-9 {
            (a - 0.5, b + 0.5)
        } else {
            (a, b)
        }
    };
    let ((x0, x1), (y0, y1)) = (pad(x0, x1), pad(y0, y1));
    let root = BitMapBackend::new(path, (640, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| perr(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .margin(10)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| perr(e.to_string()))?;
    chart
        .draw_series(
            pts.iter()
                .map(|(x, y, c)| Circle::new((*x, *y), 2, c.filled())),
        )
        .map_err(|e| perr(e.to_string()))?;
    root.present().map_err(|e| perr(e.to_string()))?;
    Ok(())
}
