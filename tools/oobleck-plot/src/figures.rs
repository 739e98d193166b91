//! Filling the figures from the tables and frames of oobleck runs and analyses.
//! Every error names the file and column (or frame) at fault.

use std::path::Path;

use anyhow::{bail, Context, Result};
use oobleck_analysis::network::ContactFrames;
use oobleck_formats::{read_frames, read_interactions, read_table, Table};
use oobleck_geometry::Dim;

use crate::{LinePlot, PolarMap, Scatter, ScatterGroup, Slice};

/// The provenance key-values of a picture: tool, version, parameters (the
/// subcommand and its options), and the SHA-256 of each input that exists (a table's
/// part files when it has no single file yet).
pub fn provenance(version: &str, parameters: &str, inputs: &[std::path::PathBuf]) -> Result<Vec<(String, String)>> {
    let mut p = oobleck_formats::Provenance::new("oobleck-plot", version, parameters);
    for f in inputs {
        let files = if f.is_file() {
            vec![f.clone()]
        } else if f.is_dir() || oobleck_formats::parts_dir_for(f).is_dir() {
            oobleck_formats::list_parts_of(f)?
        } else {
            vec![]
        };
        for file in files {
            p.add_input(&file).with_context(|| format!("cannot hash {}", file.display()))?;
        }
    }
    Ok(p.to_key_values())
}

fn table(path: &Path) -> Result<Table> {
    read_table(path).with_context(|| format!("cannot read the table {}", path.display()))
}

fn col<'a>(t: &'a Table, path: &Path, name: &str) -> Result<&'a [f64]> {
    match t.f64(name) {
        Ok(v) => Ok(v),
        Err(_) => {
            let have: Vec<&str> = t.columns.iter().map(|c| c.name.as_str()).collect();
            bail!("{}: no f64 column {name} (columns: {})", path.display(), have.join(", "))
        }
    }
}

fn label(t: &Table, name: &str) -> String {
    match t.unit(name) {
        Some(u) if !u.is_empty() && u != "1" => format!("{name} / {u}"),
        _ => name.to_string(),
    }
}

/// Columns `ys` against column `x` of any table (a run's series by default), one line per
/// column in one figure (e.g. `eta_r` with its hydro, contact and dashpot parts, or `n1` with
/// `n2`); the columns must share a unit, which labels the vertical axis.
pub fn series(path: &Path, x: &str, ys: &[String], log_y: bool) -> Result<LinePlot> {
    let t = table(path)?;
    let xs = col(&t, path, x)?;
    let Some(first) = ys.first() else { anyhow::bail!("{}: no column to plot (--y)", path.display()) };
    let unit = |c: &str| t.unit(c).unwrap_or("").to_string();
    if let Some(other) = ys.iter().find(|c| unit(c) != unit(first)) {
        anyhow::bail!(
            "{}: columns {first} [{}] and {other} [{}] have different units: plot them in separate figures",
            path.display(),
            unit(first),
            unit(other)
        );
    }
    let mut series = Vec::new();
    for y in ys {
        let values = col(&t, path, y)?;
        series.push((y.clone(), xs.iter().copied().zip(values.iter().copied()).collect()));
    }
    let y_label = if ys.len() == 1 {
        label(&t, first)
    } else {
        match unit(first).as_str() {
            "" | "1" => ys.join(", "),
            u => format!("{} / {u}", ys.join(", ")),
        }
    };
    Ok(LinePlot { title: format!("{} vs {x}", ys.join(", ")), x_label: label(&t, x), y_label, series, log_y, ..Default::default() })
}

/// Flow curves from `oobleck-viscosity --collect` tables, one series per table (legend:
/// the file stem): `y` (with `y_err` as error bars) against `x`, log `y`, log `x` when `log_x`.
pub fn flow_curve(paths: &[std::path::PathBuf], x: &str, y: &str, log_x: bool) -> Result<LinePlot> {
    let mut plot = LinePlot { title: format!("flow curve: {y} vs {x}"), log_x, log_y: true, markers: true, ..Default::default() };
    for path in paths {
        let t = table(path)?;
        let (xs, ys) = (col(&t, path, x)?, col(&t, path, y)?);
        let e = col(&t, path, &format!("{y}_err"))?;
        let mut pts: Vec<(f64, f64, f64)> = xs.iter().zip(ys).zip(e).map(|((a, b), c)| (*a, *b, *c)).collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        if plot.x_label.is_empty() {
            plot.x_label = label(&t, x);
            plot.y_label = label(&t, y);
        }
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| y.to_string());
        plot.series.push((name, pts.iter().map(|p| (p.0, p.1)).collect()));
        plot.errors.push(pts.iter().map(|p| p.2).collect());
    }
    Ok(plot)
}

/// Cost against error from an `oobleck-accuracy` table: one group per scene, the CPU
/// seconds per unit strain (x) against the relative paired error |q_error| / q_reference
/// of the column `q` (y, error bars: its standard error), each point labelled by its
/// variant; the scene's horizontal line is the relative statistical error of the reference
/// mean, q_ref_err / q_reference. The reference rows (paired error 0) are left out of the
/// log axes. q_reference = q - q_error of the row.
pub fn accuracy(path: &Path, q: &str) -> Result<Scatter> {
    let t = table(path)?;
    let scene = t.utf8("scene").with_context(|| format!("{}: no scene column (an oobleck-accuracy table is expected)", path.display()))?;
    let variant =
        t.utf8("variant").with_context(|| format!("{}: no variant column (an oobleck-accuracy table is expected)", path.display()))?;
    let cost = col(&t, path, "cpu_s_per_strain")?;
    let mean = col(&t, path, q)?;
    let e = col(&t, path, &format!("{q}_error"))?;
    let ee = col(&t, path, &format!("{q}_error_err"))?;
    let re = col(&t, path, &format!("{q}_ref_err"))?;
    let mut groups: Vec<ScatterGroup> = Vec::new();
    for i in 0..t.len() {
        let reference = mean[i] - e[i];
        let k = match groups.iter().position(|g| g.name == scene[i]) {
            Some(k) => k,
            None => {
                groups.push(ScatterGroup { name: scene[i].clone(), ..Default::default() });
                groups.len() - 1
            }
        };
        if variant[i] == oobleck_analysis::variants::REFERENCE {
            groups[k].threshold = Some(re[i] / reference.abs());
            continue;
        }
        groups[k].points.push((cost[i], e[i].abs() / reference.abs(), ee[i] / reference.abs(), variant[i].clone()));
    }
    if groups.is_empty() {
        bail!("{}: the table has no row", path.display());
    }
    Ok(Scatter {
        title: format!("accuracy against cost ({q}; lines: statistical error of the reference)"),
        x_label: "CPU s per unit strain".into(),
        y_label: format!("|paired error of {q}| / {q}"),
        groups,
    })
}

/// g against r (or the gap) from `rdf.parquet`, one line per pair in `pairs`
/// (empty: every pair in the table).
pub fn rdf(path: &Path, pairs: &[String]) -> Result<LinePlot> {
    let t = table(path)?;
    let var = t.meta("oobleck.rdf.variable").unwrap_or("r").to_string();
    let x = col(&t, path, &var)?;
    let g = col(&t, path, "g")?;
    let pair = t.utf8("pair").with_context(|| format!("{}: no pair column (an oobleck-rdf table is expected)", path.display()))?;
    let mut names: Vec<String> = Vec::new();
    for p in pair {
        if !names.contains(p) && (pairs.is_empty() || pairs.contains(p)) {
            names.push(p.clone());
        }
    }
    if names.is_empty() {
        bail!("{}: column pair has none of {:?}", path.display(), pairs);
    }
    let series = names
        .iter()
        .map(|n| (n.clone(), pair.iter().zip(x.iter().zip(g)).filter(|(p, _)| *p == n).map(|(_, (a, b))| (*a, *b)).collect()))
        .collect();
    Ok(LinePlot { title: format!("g({var})"), x_label: label(&t, &var), y_label: "g".into(), series, ..Default::default() })
}

/// The angular map from `rdf_angular.parquet`.
pub fn rdf_map(path: &Path, g_max: Option<f64>) -> Result<PolarMap> {
    let t = table(path)?;
    let c: Vec<&[f64]> = ["r_lo", "r_hi", "theta_lo", "theta_hi", "g"].iter().map(|n| col(&t, path, n)).collect::<Result<_>>()?;
    let cells: Vec<[f64; 5]> = (0..t.len()).map(|k| [c[0][k], c[1][k], c[2][k], c[3][k], c[4][k]]).collect();
    let top = g_max.unwrap_or_else(|| cells.iter().map(|c| c[4]).filter(|g| g.is_finite()).fold(1.0, f64::max));
    if !(top.is_finite() && top > 0.0) {
        bail!("option --g-max = {top} is out of range: must be a number > 0");
    }
    Ok(PolarMap { title: "g(r, theta), x-y plane".into(), cells, g_max: top })
}

/// P(f/<f>) from `force_distribution.parquet`, log y.
pub fn force_distribution(path: &Path) -> Result<LinePlot> {
    let t = table(path)?;
    let (x, p) = (col(&t, path, "x")?, col(&t, path, "p")?);
    Ok(LinePlot {
        title: "P(f/<f>)".into(),
        x_label: "f / <f>".into(),
        y_label: "P".into(),
        series: vec![("P".into(), x.iter().copied().zip(p.iter().copied()).collect())],
        log_y: true,
        markers: true,
        ..Default::default()
    })
}

/// Cluster-size distribution from `cluster_sizes.parquet`, log-log.
pub fn cluster_sizes(path: &Path) -> Result<LinePlot> {
    let t = table(path)?;
    let s = t
        .i64("size")
        .map_err(|_| anyhow::anyhow!("{}: no i64 column size (an oobleck-chains cluster_sizes table is expected)", path.display()))?;
    let f = col(&t, path, "fraction")?;
    Ok(LinePlot {
        title: "strong-contact cluster sizes".into(),
        x_label: "size / particles".into(),
        y_label: "fraction of clusters".into(),
        series: vec![("fraction".into(), s.iter().map(|v| *v as f64).zip(f.iter().copied()).collect())],
        log_x: true,
        log_y: true,
        markers: true,
        ..Default::default()
    })
}

/// A slice of frame `frame` (default: the last) of a run: in 3D the spheres cut by
/// the plane `z = z0` (default: mid-box) drawn with their cross-section radius, in
/// 2D all; contacts between drawn particles from `interactions.parquet` (when
/// present) as lines from each centre along the minimum-image separation.
pub fn slice(run_dir: &Path, frame: Option<usize>, z0: Option<f64>, max_width: f64) -> Result<Slice> {
    let fpath = run_dir.join("frames.h5");
    let frames = read_frames(&fpath)?;
    if frames.is_empty() {
        bail!("{}: the file holds no frame", fpath.display());
    }
    let k = frame.unwrap_or(frames.len() - 1);
    if k >= frames.len() {
        bail!("option --frame = {k} is out of range: {} has frames 0 to {}", fpath.display(), frames.len() - 1);
    }
    if !(max_width.is_finite() && max_width >= 0.0) {
        bail!("option --max-width = {max_width} is out of range: must be a number >= 0");
    }
    let b = frames.simbox(k);
    let z = z0.unwrap_or(0.5 * b.lz);
    let mut shown = vec![None; frames.radius.len()];
    let mut circles = Vec::new();
    for (i, r) in frames.position[k].iter().enumerate() {
        let mut w = *r;
        b.wrap(&mut w);
        let a = frames.radius[i];
        let cut = match frames.dim {
            Dim::Two => Some(a),
            Dim::Three => {
                let mut dz = w.z - z;
                dz -= (dz / b.lz).round() * b.lz;
                (dz.abs() < a).then(|| (a * a - dz * dz).sqrt())
            }
        };
        if let Some(rc) = cut {
            shown[i] = Some(circles.len());
            circles.push((w.x, w.y, rc, frames.species[i]));
        }
    }
    let ipath = run_dir.join("interactions.parquet");
    let mut lines = Vec::new();
    if ipath.is_file() || oobleck_formats::parts_dir_for(&ipath).is_dir() {
        let cf = ContactFrames::from_interactions(&read_interactions(&ipath)?, &frames.radius)?;
        if let Some((_, contacts)) = cf.frames.get(&(k as i64)) {
            for c in contacts {
                if let (Some(a), Some(_)) = (shown[c.i], shown[c.j]) {
                    let (x, y, _, _) = circles[a];
                    let d = c.n * c.r;
                    lines.push((x, y, x + d.x, y + d.y, c.f_normal));
                }
            }
        }
    }
    let where_ = if frames.dim == Dim::Three { format!(", slice z = {z:.2} a") } else { String::new() };
    Ok(Slice { title: format!("frame {k}, strain {:.3}{where_}", frames.strain[k]), lx: b.lx, ly: b.ly, circles, lines, max_width })
}
