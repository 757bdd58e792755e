//! How far from the lamp's exact projection does the detector put it, and how far from the
//! commanded pose does the servo settle? (issue 14: where the 0.2-0.4 mm are lost)
//!
//! ```text
//! cargo run --release --example detector_error -- [--poses N] [--seed S] [--scenario FILE]
//!     [--dimming F] [--settle M] [--centroid-level L] [--occlusion [--wide]]
//! ```
//!
//! On `N` poses drawn by the scenario's target sampler (uniform in its joint ranges, lamp in the
//! workspace, safe; default 10000, the defaults' scenario if none is given) it observes the lamp
//! with both cameras and compares the detector's position with the exact projection of the
//! lamp's centre (camera as it is, pixel centres at integer coordinates): bias (mean), spread
//! (standard deviation) per axis, the RMS of the 2-D error, its 99th percentile and maximum, and
//! how often the lamp was not found, for each detector method (`rectangle`, the paper's, and
//! `centroid`) without and with the sensor noise of the scenario. The line `exact rounding`
//! is the exact projection rounded to the 0.5-pixel grid: the paper's detector at its best.
//! `--dimming F` runs the same with the lamp dimmed to `F` (a disturbance of the `dimming`
//! kind); `--centroid-level L` sets the centroid detector's level. `--settle M` also makes `M` moves to sampled poses on the scenario's rig (rapier if
//! the scenario says so) and gives, after each settled move, the lamp's distance from where the
//! commanded joint angles put it (mm) and the largest joint error (rad).
//!
//! `--occlusion` measures instead what the arm's links do to the lamp's image (issue 26,
//! docs/detector.md): on the same poses, how many views the arm covers partly (0 < covered
//! fraction < 1 of the lamp's disk) or wholly; how far each detector's position moves in the
//! partly covered views against the same view rendered unoccluded (same noise draws), and how
//! often such a view is lost; and how often a reflex fools each detector (a detection more
//! than 3 px from the lamp's projection) when the lamp is covered, first in the covered views
//! of the poses, then in every view with the lamp's light removed (dimming 0: the image of a
//! wholly covered lamp). The reflex: one per view, uniform in the image, peak uniform in
//! 50-1000 gray levels, sigma 1 px, drawn from `--seed`. `--wide` draws the poses uniformly in
//! the arm's joint limits instead (every posture family, the lamp anywhere in both images, no
//! workspace or safety check), where the arm does cover the lamp.
use anyhow::{Context, Result, bail};
use nalgebra::Vector2;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;
use visuomotor::camera::{DetectError, Detection, DetectionMethod, NotVisibleCause, StereoCameras};
use visuomotor::experiment::build_rig;
use visuomotor::rig::move_to;
use visuomotor::robot::{ArmModel, Joints};
use visuomotor::safety::{SafetyChecker, TargetSampler};
use visuomotor::scenario::Scenario;

struct Args {
    poses: usize,
    seed: u64,
    scenario: Option<PathBuf>,
    dimming: Option<f64>,
    settle: usize,
    level: Option<f64>,
    occlusion: bool,
    wide: bool,
}

fn args() -> Result<Args> {
    let mut a = Args {
        poses: 10_000,
        seed: 1,
        scenario: None,
        dimming: None,
        settle: 0,
        level: None,
        occlusion: false,
        wide: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(k) = it.next() {
        let mut val = || it.next().with_context(|| format!("{k} needs a value"));
        match k.as_str() {
            "--poses" => a.poses = val()?.parse().context("--poses")?,
            "--seed" => a.seed = val()?.parse().context("--seed")?,
            "--scenario" => a.scenario = Some(PathBuf::from(val()?)),
            "--dimming" => a.dimming = Some(val()?.parse().context("--dimming")?),
            "--settle" => a.settle = val()?.parse().context("--settle")?,
            "--centroid-level" => a.level = Some(val()?.parse().context("--centroid-level")?),
            "--occlusion" => a.occlusion = true,
            "--wide" => a.wide = true,
            other => bail!("unknown argument {other}"),
        }
    }
    Ok(a)
}

/// The errors of one camera (pixels, detector minus exact projection).
#[derive(Default)]
struct Errors {
    e: Vec<Vector2<f64>>,
    /// The detector failed on a visible lamp.
    lost: usize,
    /// Occluded by the arm or out of the image: not the detector's error.
    hidden: usize,
}

impl Errors {
    fn line(&self, what: &str) -> String {
        let n = self.e.len().max(1) as f64;
        let mean = self.e.iter().sum::<Vector2<f64>>() / n;
        let var = self
            .e
            .iter()
            .map(|e| (e - mean).component_mul(&(e - mean)))
            .sum::<Vector2<f64>>()
            / (n - 1.0).max(1.0);
        let mut r: Vec<f64> = self.e.iter().map(|e| e.norm()).collect();
        r.sort_by(f64::total_cmp);
        let rms = (r.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
        let p99 = r.get(((r.len() as f64 * 0.99) as usize).min(r.len().saturating_sub(1)));
        format!(
            "| {what} | {:+.3}, {:+.3} | {:.3}, {:.3} | {:.3} | {:.3} | {:.3} | {} | {} |",
            mean.x,
            mean.y,
            var.x.sqrt(),
            var.y.sqrt(),
            rms,
            p99.copied().unwrap_or(f64::NAN),
            r.last().copied().unwrap_or(f64::NAN),
            self.lost,
            self.hidden
        )
    }
}

fn main() -> Result<()> {
    let a = args()?;
    let scn = match &a.scenario {
        Some(p) => Scenario::load(p).map_err(|e| anyhow::anyhow!("{e}"))?,
        None => Scenario::default(),
    }
    .resolve();
    let model = ArmModel::puma562()?;
    let checker = SafetyChecker::new(scn.safety.clone());
    let mut sampler = TargetSampler::new(scn.sampler, a.seed);
    let poses: Vec<Joints> = if a.wide {
        wide_poses(&scn, &model, a.poses, a.seed)?
    } else {
        (0..a.poses)
            .map(|_| sampler.sample(&model, &checker))
            .collect::<Result<_, _>>()
            .map_err(|e| anyhow::anyhow!("sampling poses: {e}"))?
    };
    println!(
        "{} poses (seed {}), cameras and lamp of {}{}",
        poses.len(),
        a.seed,
        a.scenario
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or("the defaults".into())
            + if a.wide {
                ", poses uniform in the joint limits"
            } else {
                ""
            },
        a.dimming
            .map(|d| format!(", lamp dimmed to {d}"))
            .unwrap_or_default()
    );
    if a.occlusion {
        return occlusion(&scn, &model, &poses, a.seed);
    }
    println!(
        "\n| camera, detector, noise | bias x, y (px) | spread x, y (px) | RMS (px) | p99 (px) | max (px) | lost | hidden |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let sigma = scn.cameras.noise.sigma;
    // The paper's detector at its best: the exact projection rounded to 0.5 px.
    let cams0 = StereoCameras::new(scn.cameras.clone()).map_err(|e| anyhow::anyhow!("{e}"))?;
    for k in 0..2 {
        let mut er = Errors::default();
        for q in &poses {
            let lamp = model.lamp_position(q);
            if let Some(p) = cams0.project(k, &lamp) {
                er.e.push(p.map(|x| (2.0 * x).round() / 2.0) - p);
            }
        }
        println!("{}", er.line(&format!("{k}, exact rounding to 0.5 px, -")));
    }
    for method in [DetectionMethod::Rectangle, DetectionMethod::Centroid] {
        for noise in [0.0, sigma] {
            let mut cfg = scn.cameras.clone();
            cfg.detector.method = method;
            cfg.noise.sigma = noise;
            if let Some(l) = a.level {
                cfg.detector.centroid_level = l;
            }
            let mut cams = StereoCameras::new(cfg).map_err(|e| anyhow::anyhow!("{e}"))?;
            if let Some(d) = a.dimming {
                cams.set_lamp_dimming(d)?;
            }
            let mut rng = ChaCha8Rng::seed_from_u64(a.seed ^ 0x5eed);
            let mut er = [Errors::default(), Errors::default()];
            let mut causes = std::collections::BTreeMap::<String, usize>::new();
            for q in &poses {
                let lamp = model.lamp_position(q);
                for (k, e) in er.iter_mut().enumerate() {
                    // Only where the lamp is visible: occlusion is not the detector's error.
                    let Some(exact) = cams.project(k, &lamp) else {
                        continue;
                    };
                    match cams.observe_camera(k, &model, q, &lamp, &mut rng) {
                        Ok(d) => e.e.push(d.position - exact),
                        Err(DetectError::NotVisible { .. }) => e.hidden += 1,
                        Err(err) => {
                            e.lost += 1;
                            let s = err.to_string();
                            let kind = s.split(':').next().unwrap_or(&s).to_string();
                            *causes.entry(kind).or_default() += 1;
                        }
                    }
                }
            }
            for (k, e) in er.iter().enumerate() {
                println!("{}", e.line(&format!("{k}, {method:?}, sigma {noise}")));
            }
            if !causes.is_empty() {
                println!("|   lost: {causes:?} | | | | | | | |");
            }
        }
    }
    if a.settle > 0 {
        settle(&scn, &model, &poses, a.settle)?;
    }
    Ok(())
}

/// The servo's settle error at the lamp over `m` moves to the first poses.
fn settle(scn: &Scenario, model: &ArmModel, poses: &[Joints], m: usize) -> Result<()> {
    let mut rig = build_rig(scn)?;
    let mut lamp_mm = Vec::new();
    let mut joint_rad = Vec::new();
    let mut failed = 0;
    for q in poses.iter().take(m) {
        match move_to(rig.as_mut(), q) {
            Ok(_) => {
                let truth = rig.lamp_truth()?;
                let enc = rig.encoders()?;
                lamp_mm.push((truth - model.lamp_position(q)).norm() * 1e3);
                joint_rad.push((enc - q).abs().max());
            }
            Err(_) => failed += 1,
        }
    }
    let stats = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let n = v.len().max(1) as f64;
        (
            v.iter().sum::<f64>() / n,
            v.get(v.len() / 2).copied().unwrap_or(f64::NAN),
            v.last().copied().unwrap_or(f64::NAN),
        )
    };
    let (lm, lmed, lmax) = stats(&mut lamp_mm);
    let (jm, jmed, jmax) = stats(&mut joint_rad);
    println!(
        "\nsettle ({} rig, {} moves, {failed} not made): lamp from the commanded pose's lamp: mean {lm:.4} mm, median {lmed:.4}, max {lmax:.4}; largest joint error: mean {jm:.2e} rad, median {jmed:.2e}, max {jmax:.2e}",
        rig.name(),
        lamp_mm.len()
    );
    Ok(())
}

/// Mean, median and maximum.
fn mean_median_max(v: &mut [f64]) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let median = if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    (v.iter().sum::<f64>() / n as f64, median, v[n - 1])
}

/// The rig of the scenario with a detector method (and the on/off test always, if asked).
fn rig_with(scn: &Scenario, method: DetectionMethod, always_on_off: bool) -> Result<StereoCameras> {
    let mut cfg = scn.cameras.clone();
    cfg.detector.method = method;
    cfg.detector.always_check_on_off = always_on_off;
    StereoCameras::new(cfg).map_err(|e| anyhow::anyhow!("{e}"))
}

/// The kind of a detector's failure (the text before its first colon; for a covered lamp, of
/// the detector's report inside).
fn kind(e: &DetectError) -> String {
    let inner = match e {
        DetectError::NotVisible {
            cause: NotVisibleCause::Occluded {
                detector: Some(d), ..
            },
            ..
        } => d.as_ref(),
        e => e,
    };
    let s = inner.to_string();
    s.split(" in camera").next().unwrap_or(&s).to_string()
}

/// The `--occlusion` measurement (see the file's head).
fn occlusion(scn: &Scenario, model: &ArmModel, poses: &[Joints], seed: u64) -> Result<()> {
    let cams = rig_with(scn, DetectionMethod::Rectangle, false)?;
    // (pose, camera, covered fraction) of the views the arm covers.
    let mut partly: Vec<(usize, usize, f64)> = Vec::new();
    let mut wholly: Vec<(usize, usize)> = Vec::new();
    let mut views = 0;
    for (i, q) in poses.iter().enumerate() {
        let lamp = model.lamp_position(q);
        for k in 0..2 {
            if cams.project(k, &lamp).is_none() {
                continue;
            }
            views += 1;
            let f = cams.covered_fraction(k, model, q, &lamp);
            if f >= 1.0 {
                wholly.push((i, k));
            } else if f > 0.0 {
                partly.push((i, k, f));
            }
        }
    }
    let per_cam = |k: usize| partly.iter().filter(|p| p.1 == k).count();
    let mut fr: Vec<f64> = partly.iter().map(|p| p.2).collect();
    let (fm, fmed, fmax) = mean_median_max(&mut fr);
    println!(
        "\n{views} views of the lamp in the image; partly covered: {} (camera 0: {}, camera 1: {}; covered fraction mean {fm:.3}, median {fmed:.3}, max {fmax:.3}); wholly covered: {}",
        partly.len(),
        per_cam(0),
        per_cam(1),
        wholly.len()
    );
    // What a covered view costs: the disk's 64 rays, and for a wholly covered lamp (or one too
    // dim for the regions) the full frame, lamp on and off.
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for (what, set) in [
        ("in the open", open_views(&partly, &wholly, poses.len())),
        (
            "partly covered",
            partly.iter().map(|p| (p.0, p.1)).collect(),
        ),
        ("wholly covered", wholly.clone()),
    ] {
        let n = set.len().min(300);
        if n == 0 {
            continue;
        }
        let t = std::time::Instant::now();
        for &(i, k) in set.iter().take(n) {
            let q = &poses[i];
            let lamp = model.lamp_position(q);
            std::hint::black_box(cams.observe_camera(k, model, q, &lamp, &mut rng).ok());
        }
        println!(
            "one camera's observation, lamp {what}: {:.3} ms on average over {n} views",
            t.elapsed().as_secs_f64() * 1e3 / n as f64
        );
    }
    println!(
        "\n| detector | partly covered views | found, unoccluded and covered | moved (px): mean, median, max | lost when covered |"
    );
    println!("|---|---|---|---|---|");
    for method in [DetectionMethod::Rectangle, DetectionMethod::Centroid] {
        let cams = rig_with(scn, method, false)?;
        let (mut moved, mut lost) = (
            Vec::new(),
            std::collections::BTreeMap::<String, usize>::new(),
        );
        for &(i, k, _) in &partly {
            let q = &poses[i];
            let lamp = model.lamp_position(q);
            let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (0x0cc1 + 2 * i as u64 + k as u64));
            let open = cams.observe_camera_unoccluded(k, model, q, &lamp, &mut rng.clone());
            let seen = cams.observe_camera(k, model, q, &lamp, &mut rng);
            match (open, seen) {
                (Ok(a), Ok(b)) => moved.push((a.position - b.position).norm()),
                (Ok(_), Err(e)) => *lost.entry(kind(&e)).or_default() += 1,
                (Err(_), _) => {}
            }
        }
        let n = moved.len();
        let (m, med, max) = mean_median_max(&mut moved);
        println!(
            "| {method:?} | {} | {n} | {m:.3}, {med:.3}, {max:.3} | {} {lost:?} |",
            partly.len(),
            lost.values().sum::<usize>()
        );
    }
    // A reflex beside a covered lamp.
    let covered: Vec<(usize, usize)> = partly
        .iter()
        .map(|p| (p.0, p.1))
        .chain(wholly.iter().copied())
        .collect();
    let all: Vec<(usize, usize)> = (0..poses.len()).flat_map(|i| [(i, 0), (i, 1)]).collect();
    println!(
        "\n| views, detector | views | false detections (at the reflex) | lamp found | rejected |"
    );
    println!("|---|---|---|---|---|");
    for (what, set, dark) in [
        ("covered views of the poses", &covered, false),
        ("every view, lamp light removed (dimming 0)", &all, true),
    ] {
        for (method, always) in [
            (DetectionMethod::Rectangle, false),
            (DetectionMethod::Centroid, false),
            (DetectionMethod::Rectangle, true),
        ] {
            let mut cams = rig_with(scn, method, always)?;
            if dark {
                cams.set_lamp_dimming(0.0)?;
            }
            let mut draw = ChaCha8Rng::seed_from_u64(seed ^ 0x0ef1e);
            let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
            let (mut fooled, mut found, mut rejected) = (0usize, 0usize, 0usize);
            let mut n = 0;
            for &(i, k) in set.iter() {
                let q = &poses[i];
                let lamp = model.lamp_position(q);
                let Some(exact) = cams.project(k, &lamp) else {
                    continue;
                };
                n += 1;
                let cam = cams.camera(k);
                let at = Vector2::new(
                    draw.random_range(0.0..cam.width as f64 - 1.0),
                    draw.random_range(0.0..cam.height as f64 - 1.0),
                );
                let peak = draw.random_range(50.0..1000.0);
                cams.clear_reflexes();
                cams.add_reflex(k, at, peak)?;
                let r: Result<Detection, DetectError> =
                    cams.observe_camera(k, model, q, &lamp, &mut rng);
                match r {
                    Ok(d) if (d.position - exact).norm() > 3.0 => fooled += 1,
                    Ok(_) => found += 1,
                    Err(_) => rejected += 1,
                }
            }
            let label = format!(
                "{what}, {method:?}{}",
                if always {
                    ", on/off always checked"
                } else {
                    ""
                }
            );
            println!("| {label} | {n} | {fooled} | {found} | {rejected} |");
        }
    }
    Ok(())
}

/// `n` poses uniform in the arm's joint limits whose lamp projects into both images.
fn wide_poses(scn: &Scenario, model: &ArmModel, n: usize, seed: u64) -> Result<Vec<Joints>> {
    let cams = StereoCameras::new(scn.cameras.clone()).map_err(|e| anyhow::anyhow!("{e}"))?;
    let lim = model.joint_limits();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut poses = Vec::with_capacity(n);
    while poses.len() < n {
        let q = Joints::new(
            rng.random_range(lim[0].0..lim[0].1),
            rng.random_range(lim[1].0..lim[1].1),
            rng.random_range(lim[2].0..lim[2].1),
        );
        if cams.project_stereo(&model.lamp_position(&q)).is_some() {
            poses.push(q);
        }
    }
    Ok(poses)
}

/// The views (pose, camera) of `n` poses that are neither partly nor wholly covered (the lamp's
/// centre in the image or not: an out-of-image view fails at once).
fn open_views(
    partly: &[(usize, usize, f64)],
    wholly: &[(usize, usize)],
    n: usize,
) -> Vec<(usize, usize)> {
    (0..n)
        .flat_map(|i| [(i, 0), (i, 1)])
        .filter(|v| !partly.iter().any(|p| (p.0, p.1) == *v) && !wholly.contains(v))
        .take(300)
        .collect()
}
