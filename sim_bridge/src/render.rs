//! Pictures of episodes: the arena, the goal base, the pucks' and the robot's paths, drawn
//! to PNG with plotters (no text, so no font is needed).
//!
//! Colours: walls grey, the puck fence light grey, goal base yellow, robot path blue
//! (final footprint dark blue), puck paths red (a new segment after every respawn; final
//! pucks filled red), deliveries green crosses.

use crate::geom::Pose2D;
use crate::world::{puck_id, World};
use eslas_msgs::EpisodeEvent;
use plotters::prelude::*;
use std::path::Path;
use thiserror::Error;

/// A failed rendering.
#[derive(Debug, Error)]
pub enum RenderError {
    /// The drawing backend failed (e.g. the file cannot be written).
    #[error("rendering {path}: {message}")]
    Backend {
        /// The output file.
        path: String,
        /// The backend's message.
        message: String,
    },
}

/// What happened in a run, recorded tick by tick for a picture.
#[derive(Debug, Clone, Default)]
pub struct EpisodeTrace {
    /// Robot poses, one per tick.
    pub robot: Vec<Pose2D>,
    /// Per puck, its path segments (a new segment starts at every respawn).
    pub pucks: Vec<Vec<Vec<(f64, f64)>>>,
    /// Where pucks were delivered (their last position before the respawn).
    pub deliveries: Vec<(f64, f64)>,
}

impl EpisodeTrace {
    /// Records the current state of `world` after a step that returned `events` (pass `&[]`
    /// for the initial state): a delivered puck's last position is marked and it starts a
    /// new path segment, as do all pucks after a timeout or reset.
    pub fn record(&mut self, world: &World, events: &[EpisodeEvent]) {
        self.robot.push(world.robot_pose());
        let poses = world.puck_poses();
        if self.pucks.len() < poses.len() {
            self.pucks.resize(poses.len(), Vec::new());
        }
        let all = events.iter().any(|e| e.outcome != EpisodeEvent::DELIVERED);
        for (i, p) in poses.iter().enumerate() {
            let id = puck_id(i);
            let delivered = events
                .iter()
                .any(|e| e.outcome == EpisodeEvent::DELIVERED && e.object_id == id);
            let segs = &mut self.pucks[i];
            if delivered {
                if let Some(&last) = segs.last().and_then(|s| s.last()) {
                    self.deliveries.push(last);
                }
            }
            if segs.is_empty() || delivered || all {
                segs.push(Vec::new());
            }
            if let Some(seg) = segs.last_mut() {
                seg.push((p.x_m, p.y_m));
            }
        }
    }
}

fn disc(x: f64, y: f64, r: f64) -> Vec<(f64, f64)> {
    (0..48)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 48.0;
            (x + r * libm::cos(a), y + r * libm::sin(a))
        })
        .collect()
}

/// Draws `trace` in the world of `world`'s configuration to a PNG of `size_px` square pixels.
pub fn render_png(
    world: &World,
    trace: &EpisodeTrace,
    path: &Path,
    size_px: u32,
) -> Result<(), RenderError> {
    let err = |e: String| RenderError::Backend {
        path: path.display().to_string(),
        message: e,
    };
    let c = world.config();
    let hw = c.arena_width_m / 2.0;
    let hh = c.arena_height_m / 2.0;
    let t = c.wall_thickness_m;
    let aspect = (hh + t) / (hw + t);
    let (wpx, hpx) = (size_px, ((size_px as f64) * aspect).round().max(1.0) as u32);
    let root = BitMapBackend::new(path, (wpx, hpx)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .margin(0)
        .build_cartesian_2d(-(hw + t)..(hw + t), -(hh + t)..(hh + t))
        .map_err(|e| err(e.to_string()))?;
    let grey = RGBColor(120, 120, 120);
    for (x0, y0, x1, y1) in [
        (-hw - t, hh, hw + t, hh + t),
        (-hw - t, -hh - t, hw + t, -hh),
        (hw, -hh - t, hw + t, hh + t),
        (-hw - t, -hh - t, -hw, hh + t),
    ] {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x0, y0), (x1, y1)],
                grey.filled(),
            )))
            .map_err(|e| err(e.to_string()))?;
    }
    if let Some(inset) = c.puck_fence_inset_m {
        let (fw, fh) = (hw - inset, hh - inset);
        let light = RGBColor(190, 190, 190);
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(-fw, -fh), (fw, -fh), (fw, fh), (-fw, fh), (-fw, -fh)],
                light.stroke_width(2),
            )))
            .map_err(|e| err(e.to_string()))?;
    }
    let g = world.goal();
    chart
        .draw_series(std::iter::once(Polygon::new(
            disc(g.x_m, g.y_m, g.radius_m),
            RGBColor(250, 215, 40).filled(),
        )))
        .map_err(|e| err(e.to_string()))?;
    let red = RGBColor(210, 40, 40);
    for segs in &trace.pucks {
        for seg in segs {
            chart
                .draw_series(LineSeries::new(seg.iter().copied(), red.stroke_width(2)))
                .map_err(|e| err(e.to_string()))?;
            if let Some(&(x, y)) = seg.first() {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        disc(x, y, c.puck_radius_m),
                        red.mix(0.25).filled(),
                    )))
                    .map_err(|e| err(e.to_string()))?;
            }
        }
    }
    let blue = RGBColor(30, 80, 220);
    chart
        .draw_series(LineSeries::new(
            trace.robot.iter().map(|p| (p.x_m, p.y_m)),
            blue.stroke_width(2),
        ))
        .map_err(|e| err(e.to_string()))?;
    for p in world.puck_poses() {
        chart
            .draw_series(std::iter::once(Polygon::new(
                disc(p.x_m, p.y_m, c.puck_radius_m),
                red.filled(),
            )))
            .map_err(|e| err(e.to_string()))?;
    }
    let green = RGBColor(20, 150, 40);
    let s = 0.12;
    for &(x, y) in &trace.deliveries {
        chart
            .draw_series([
                PathElement::new(vec![(x - s, y - s), (x + s, y + s)], green.stroke_width(3)),
                PathElement::new(vec![(x - s, y + s), (x + s, y - s)], green.stroke_width(3)),
            ])
            .map_err(|e| err(e.to_string()))?;
    }
    let r = world.robot_pose();
    let (cy, sy) = (libm::cos(r.yaw_rad), libm::sin(r.yaw_rad));
    let (l, w) = (c.robot_length_m / 2.0, c.robot_width_m / 2.0);
    let corner = |a: f64, b: f64| (r.x_m + a * cy - b * sy, r.y_m + a * sy + b * cy);
    let body = vec![corner(l, w), corner(-l, w), corner(-l, -w), corner(l, -w)];
    let dark = RGBColor(10, 30, 120);
    chart
        .draw_series(std::iter::once(Polygon::new(body, dark.filled())))
        .map_err(|e| err(e.to_string()))?;
    // Heading marker: a white line from the centre to the front.
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![corner(0.0, 0.0), corner(l, 0.0)],
            WHITE.stroke_width(2),
        )))
        .map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::WorldConfig;

    #[test]
    fn renders_a_png() {
        let mut world = World::new(WorldConfig::default()).unwrap();
        let mut trace = EpisodeTrace::default();
        trace.record(&world, &[]);
        for _ in 0..400 {
            let e = crate::chase_effort(&world.ground_truth());
            let events = world.step(&e);
            trace.record(&world, &events);
        }
        assert!(trace.robot.len() > 400);
        let dir = std::env::temp_dir().join(format!("eslas_render_test_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("episode.png");
        render_png(&world, &trace, &path, 300).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        std::fs::remove_dir_all(&dir).unwrap();
        let bad = render_png(&world, &trace, Path::new("/nonexistent-dir/x.png"), 100);
        assert!(bad.is_err());
    }
}
