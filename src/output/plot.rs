//! PNG plots drawn by the program itself (plotters, bitmap backend, an embedded DejaVu Sans font
//! so nothing is needed from the system).

use plotters::prelude::*;
use std::path::Path;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

fn register() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// A log-log plot of peak collision force against velocity (the paper's Fig. 6): the DEM points,
/// the Hertz tip-sphere estimate and the fitted power law.
pub fn force_velocity_png(
    path: &Path,
    points: &[(f64, f64)],
    hertz: &[(f64, f64)],
    fit: (f64, f64),
    title: &str,
) -> Result<(), String> {
    register();
    let root = BitMapBackend::new(path, (900, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let vs = points.iter().chain(hertz).map(|p| p.0);
    let fs = points.iter().chain(hertz).map(|p| p.1);
    let (vmin, vmax) = vs.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let (fmin, fmax) = fs.fold((f64::INFINITY, 0.0f64), |(a, b), f| (a.min(f), b.max(f)));
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(
            (vmin * 0.8..vmax * 1.25).log_scale(),
            (fmin * 0.6..fmax * 1.6).log_scale(),
        )
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("collision velocity v [m/s]")
        .y_desc("peak collision force F [N]")
        .y_label_formatter(&|f| format!("{f:.1e}"))
        .x_label_formatter(&|v| format!("{v}"))
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(|e| e.to_string())?;
    let (a, b) = fit;
    let curve: Vec<(f64, f64)> = (0..=50)
        .map(|k| vmin * 0.8 * (vmax * 1.25 / (vmin * 0.8)).powf(k as f64 / 50.0))
        .map(|v| (v, a * v.powf(b)))
        .collect();
    chart
        .draw_series(LineSeries::new(curve, BLUE.stroke_width(2)))
        .map_err(|e| e.to_string())?
        .label(format!("fit F = {a:.3e} v^{b:.3}"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(hertz.iter().copied(), RED.stroke_width(2)))
        .map_err(|e| e.to_string())?
        .label("Hertz, sphere of the tip radius (v^1.2)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    chart
        .draw_series(points.iter().map(|&p| Circle::new(p, 6, BLACK.filled())))
        .map_err(|e| e.to_string())?
        .label("DEM (breakwater)")
        .legend(|(x, y)| Circle::new((x + 10, y), 5, BLACK.filled()));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    #[test]
    fn writes_a_png() {
        let path = std::env::temp_dir().join(format!("bw-plot-{}.png", std::process::id()));
        let pts = [(0.5, 4e5), (1.0, 9e5), (2.0, 2e6)];
        let hz = [(0.5, 3e5), (1.0, 7e5), (2.0, 1.6e6)];
        super::force_velocity_png(&path, &pts, &hz, (9e5, 1.1), "test").unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        assert!(bytes.len() > 10_000);
    }
}
