//! How much of a trained network's positioning error comes from its outputs `θ`, `A`, and how
//! much from where its reference vectors `w` lie (the partition of section II)?
//!
//! ```text
//! cargo run --release --example network_floor -- OUT_DIR [--w SNAPSHOT.csv] [--steps T]
//!     [--targets N] [--seed S]
//! ```
//!
//! `OUT_DIR` is the output folder of a run (`learner_state.json` and `scenario.toml` are read
//! from it: the cameras, safety zones, sampler and segment events of the scenario). `--w`
//! replaces the reference vectors by those of a snapshot (`network/tNNNNN.csv`; then only the
//! true outputs are evaluated, the trained ones belong to other `w`) and `--steps`
//! sets the step count `t` (it selects `λ_mix(t)` of (17) for the averaged output); the arm
//! carries the scenario's segment changes with `at_trial <=` that `t`, or without `--steps`
//! the run's `trials_done` (`summary.json`).
//!
//! On `N` fresh targets (kinematic arm, exact projection rounded to the detector's 0.5-pixel
//! steps, and once unrounded) it evaluates, with the network's `w`, four sets of outputs: the
//! trained `θ` and `A`; the true `θ(w)` (the joint angles at which the cameras see the lamp at
//! `w`); the true `A(w)` (pseudo-inverse of the true image Jacobian there); and both. "Both" is
//! each unit carrying the exact tangent map of the inverse kinematics at its `w`: what remains is
//! the error of the partition and of the averaging (16)-(18), not of the learning rules (9)-(10).
//! (Not a strict lower bound: a least-squares linear fit over a cell can beat the tangent map.)
//!
//! `--retrain K` adds a fifth set: the network's outputs (the true ones with `--w`) trained
//! for `K` more trials with the paper's rules (9)-(10), its reference vectors frozen (`ε = 0`)
//! and `ε'`, `λ'`, `λ_mix` held at their values at `t`, on fresh targets (kinematic arm, no
//! safety check): how far the learning rules get on this partition, given all the time they
//! want. Neural gas only.
//!
//! The camera floor of one fine move: from a pose `d` mm off the target in a random direction,
//! one move (18) with the true image Jacobian of that pose, observations rounded to 0.5 px. The
//! result carries the rounding of `u_target` and that of `v0`, two independent errors, where the
//! oracle's coarse move (which lands in the target's own rounding cell) carries one.
//!
//! It also prints how the units' lamp positions spread over the workspace against the targets'
//! (distance from the shoulder, and depth `x` towards the cameras), and where the worst targets
//! lie relative to the nearest unit.
use anyhow::{Context, Result, bail};
use nalgebra::{Point3, Vector3, Vector4};
use rand::RngExt;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;
use visuomotor::camera::StereoCameras;
use visuomotor::experiment::oracle::{self, Oracle};
use visuomotor::learn::{self, Learner, LearnerState};
use visuomotor::robot::ArmModel;
use visuomotor::safety::{SafetyChecker, TargetSampler};
use visuomotor::scenario::{Clock, Event, Scenario};
use visuomotor::stats::{Rule, quantile};

fn quantise(u: Vector4<f64>) -> Vector4<f64> {
    u.map(|x| (2.0 * x).round() / 2.0)
}

/// Per unit: true theta, true A (row-major), and the lamp position the cameras see at w.
type Truth = ([f64; 3], [f64; 12], Point3<f64>);

struct Args {
    dir: PathBuf,
    w: Option<PathBuf>,
    steps: Option<u64>,
    targets: usize,
    seed: u64,
    retrain: usize,
}

fn args() -> Result<Args> {
    let mut it = std::env::args().skip(1);
    let mut a = Args {
        dir: PathBuf::new(),
        w: None,
        steps: None,
        targets: 2000,
        seed: 99,
        retrain: 0,
    };
    let mut dir = None;
    while let Some(s) = it.next() {
        let mut val = |name: &str| it.next().with_context(|| format!("{name} needs a value"));
        match s.as_str() {
            "--w" => a.w = Some(val("--w")?.into()),
            "--steps" => a.steps = Some(val("--steps")?.parse()?),
            "--targets" => a.targets = val("--targets")?.parse()?,
            "--seed" => a.seed = val("--seed")?.parse()?,
            "--retrain" => a.retrain = val("--retrain")?.parse()?,
            _ if s.starts_with("--") => bail!("unknown option {s}"),
            _ => dir = Some(PathBuf::from(s)),
        }
    }
    a.dir = dir.context(
        "usage: network_floor OUT_DIR [--w SNAPSHOT.csv] [--steps T] [--targets N] [--seed S] [--retrain K]",
    )?;
    Ok(a)
}

fn read_w(path: &PathBuf, n: usize) -> Result<Vec<[f64; 4]>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
    let mut w = Vec::new();
    for (i, line) in text.lines().skip(1).enumerate() {
        let f: Vec<f64> = line
            .split(',')
            .skip(1)
            .map(str::parse)
            .collect::<Result<_, _>>()
            .with_context(|| format!("{}:{}", path.display(), i + 2))?;
        if f.len() != 4 {
            bail!("{}:{}: expected unit,w1,w2,w3,w4", path.display(), i + 2);
        }
        w.push([f[0], f[1], f[2], f[3]]);
    }
    if w.len() != n {
        bail!("{}: {} units, the state has {n}", path.display(), w.len());
    }
    Ok(w)
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn stats(v: &mut [f64]) -> String {
    v.sort_by(f64::total_cmp);
    let q = |p: f64| quantile(v, p, Rule::Rounded).unwrap_or(f64::NAN);
    format!(
        "mean {:6.2} median {:6.2} p90 {:6.2}",
        mean(v),
        q(0.5),
        q(0.9)
    )
}

fn main() -> Result<()> {
    let a = args()?;
    let state_path = a.dir.join("learner_state.json");
    // from_json reads every schema version (older ones wrote some floats as strings).
    let mut state = LearnerState::from_json(
        &std::fs::read_to_string(&state_path)
            .with_context(|| format!("{}", state_path.display()))?,
    )
    .with_context(|| format!("{}", state_path.display()))?;
    let scenario =
        Scenario::load(a.dir.join("scenario.toml")).map_err(|e| anyhow::anyhow!("{e}"))?;
    if let Some(path) = &a.w {
        let w = read_w(path, state.units.len())?;
        for (u, w) in state.units.iter_mut().zip(w) {
            u.w = w;
        }
    }
    // The trial the network stands at, for the segment events: --steps, else the run's
    // trials_done (failed trials do not learn, so the state's t can be lower).
    let trials_done = std::fs::read(a.dir.join("summary.json"))
        .ok()
        .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
        .and_then(|v| v["trials_done"].as_u64());
    let at_trial_now = a.steps.or(trials_done).unwrap_or(state.steps);
    if let Some(t) = a.steps {
        state.steps = t;
    }
    let mut model = ArmModel::puma562()?;
    for e in &scenario.events {
        // A segment change on the trial clock happened if its trial is done; on the step clock
        // if that many learning steps are.
        let w = e.when();
        let happened = match w.clock {
            Clock::Trial => w.from as u64 <= at_trial_now,
            Clock::Step => w.from as u64 <= state.steps,
        };
        if let Event::Segment {
            segment, delta_mm, ..
        } = e
            && happened
        {
            model.change_segment(*segment, delta_mm * 1e-3)?;
        }
    }
    let cams = StereoCameras::new(scenario.cameras.clone()).map_err(anyhow::Error::msg)?;
    let checker = SafetyChecker::new(scenario.safety.clone());
    println!(
        "{}: t = {}, N = {}, {} targets (seed {})",
        a.dir.display(),
        state.steps,
        state.units.len(),
        a.targets,
        a.seed
    );

    // The true outputs at every unit whose w the true cameras see on the arm.
    let mut truth: Vec<Option<Truth>> = Vec::new();
    for r in &state.units {
        let w = Vector4::from(r.w);
        let t = Oracle::inverse(&model, &cams, &w).and_then(|q| {
            let d = (cams.project_stereo(&model.lamp_position(&q))? - w).norm();
            let j = oracle::jacobian(&model, &cams, &q)?;
            let pinv = (j.transpose() * j).try_inverse()? * j.transpose();
            let mut m = [0.0; 12];
            for (k, x) in m.iter_mut().enumerate() {
                *x = pinv[(k / 4, k % 4)];
            }
            (d < 1.0).then_some((<[f64; 3]>::from(q), m, model.lamp_position(&q)))
        });
        truth.push(t);
    }
    let on = truth.iter().flatten().count();
    println!(
        "{on} of {} units have w within 1 px of the image of the arm",
        truth.len()
    );
    let variant = |theta: bool, jac: bool| -> Result<Box<dyn Learner>> {
        let mut s = state.clone();
        for (r, t) in s.units.iter_mut().zip(&truth) {
            if let Some((q, m, _)) = t {
                if theta {
                    r.theta = *q;
                }
                if jac {
                    r.a = *m;
                }
            }
        }
        Ok(learn::from_state(s)?)
    };
    // With --w the trained outputs belong to other reference vectors: only "both true" means
    // anything then.
    let mut nets = vec![("true theta + A", variant(true, true)?)];
    if let Some(w) = &a.w {
        println!(
            "(reference vectors from {}: only the true outputs are evaluated)",
            w.display()
        );
    } else {
        nets.insert(0, ("trained", variant(false, false)?));
        nets.insert(1, ("true theta", variant(true, false)?));
        nets.insert(2, ("true A", variant(false, true)?));
    }

    let mut sampler = TargetSampler::new(scenario.sampler, a.seed);
    let qs = (0..a.targets)
        .map(|_| sampler.sample(&model, &checker))
        .collect::<Result<Vec<_>, _>>()?;
    if a.retrain > 0 {
        let start = truth_outputs(&a, &truth);
        let net = retrain(
            &state,
            &start,
            &model,
            &cams,
            &checker,
            &scenario,
            a.retrain,
            a.seed + 1,
        )?;
        nets.push(("retrained", net));
    }
    let mut worst_input = Vec::new();
    for quant in [true, false] {
        println!(
            "observations {}",
            if quant {
                "rounded to 0.5 px (the detector's steps)"
            } else {
                "exact"
            }
        );
        for (name, net) in &nets {
            let (mut c, mut f, mut f2) = (Vec::new(), Vec::new(), Vec::new());
            for q in &qs {
                let p = model.lamp_position(q);
                let see = |q: &Vector3<f64>| {
                    cams.project_stereo(&model.lamp_position(q))
                        .map(|u| if quant { quantise(u) } else { u })
                };
                let Some(u) = see(q) else { continue };
                let rec = net.recall(&u)?;
                let t0 = net.coarse(&rec);
                let Some(v0) = see(&t0) else { continue };
                let t1 = net.fine(&rec, &t0, &v0)?;
                let Some(v1) = see(&t1) else { continue };
                let t2 = net.fine(&rec, &t1, &v1)?;
                let e1 = (model.lamp_position(&t1) - p).norm() * 1e3;
                c.push((model.lamp_position(&t0) - p).norm() * 1e3);
                f.push(e1);
                f2.push((model.lamp_position(&t2) - p).norm() * 1e3);
                if quant && *name == "true theta + A" {
                    worst_input.push((e1, p));
                }
            }
            println!(
                "  {name:15} coarse {}  fine1 {}  fine2 {}",
                stats(&mut c),
                stats(&mut f),
                stats(&mut f2)
            );
        }
    }

    // The camera floor of one fine move, from d mm off.
    let mut dir_rng = ChaCha8Rng::seed_from_u64(a.seed + 2);
    let mut floor = String::new();
    for d_mm in [2.0, 5.0, 15.0, 30.0] {
        let mut e = Vec::new();
        for q in &qs {
            let p = model.lamp_position(q);
            let dir = Vector3::from_fn(|_, _| dir_rng.random_range(-1.0..1.0));
            let Some(dir) = dir.try_normalize(1e-9) else {
                continue;
            };
            let Some(q0) = model.inverse_position(&(p + dir * d_mm * 1e-3), q) else {
                continue;
            };
            let see = |q: &Vector3<f64>| cams.project_stereo(&model.lamp_position(q)).map(quantise);
            let (Some(u), Some(v0), Some(j)) =
                (see(q), see(&q0), oracle::jacobian(&model, &cams, &q0))
            else {
                continue;
            };
            let Some(pinv) = (j.transpose() * j).try_inverse().map(|m| m * j.transpose()) else {
                continue;
            };
            let q1 = q0 + pinv * (u - v0);
            e.push((model.lamp_position(&q1) - p).norm() * 1e3);
        }
        floor += &format!("  from {d_mm:4.1} mm off: {}\n", stats(&mut e));
    }
    println!("one fine move with the true Jacobian, observations rounded to 0.5 px:\n{floor}");

    // Where the units are against where the targets are.
    let centre = Point3::from(scenario.safety.workspace.centre);
    let units: Vec<Point3<f64>> = truth.iter().flatten().map(|t| t.2).collect();
    let targets: Vec<Point3<f64>> = qs.iter().map(|q| model.lamp_position(q)).collect();
    let hist = |pts: &[Point3<f64>], f: &dyn Fn(&Point3<f64>) -> f64, edges: &[f64]| {
        let mut h = vec![0usize; edges.len() - 1];
        for p in pts {
            let x = f(p);
            if let Some(k) = edges.windows(2).position(|e| x >= e[0] && x < e[1]) {
                h[k] += 1;
            }
        }
        h.iter()
            .map(|&n| format!("{:5.1}", 100.0 * n as f64 / pts.len().max(1) as f64))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let radius = |p: &Point3<f64>| (p - centre).norm();
    let depth = |p: &Point3<f64>| p.x;
    let r_edges = [0.0, 0.5, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 2.0];
    let x_edges = [0.0, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 2.0];
    println!("share (%) by distance from the shoulder, bins {r_edges:?} m");
    println!("  units   {}", hist(&units, &radius, &r_edges));
    println!("  targets {}", hist(&targets, &radius, &r_edges));
    println!("share (%) by depth x (towards the cameras), bins {x_edges:?} m");
    println!("  units   {}", hist(&units, &depth, &x_edges));
    println!("  targets {}", hist(&targets, &depth, &x_edges));
    worst_input.sort_by(|a, b| b.0.total_cmp(&a.0));
    let nearest = |p: &Point3<f64>| {
        units
            .iter()
            .map(|u| (u - p).norm())
            .fold(f64::INFINITY, f64::min)
            * 1e3
    };
    let n10 = (worst_input.len() / 10).max(1);
    let (worst, rest) = worst_input.split_at(n10);
    let total: f64 = worst_input.iter().map(|w| w.0).sum();
    println!(
        "true theta + A: the worst 10% of targets carry {:.0}% of the summed fine-1 error; \
         nearest unit {:.0} mm away from them (mean), {:.0} mm from the others",
        100.0 * worst.iter().map(|w| w.0).sum::<f64>() / total,
        mean(&worst.iter().map(|w| nearest(&w.1)).collect::<Vec<_>>()),
        mean(&rest.iter().map(|w| nearest(&w.1)).collect::<Vec<_>>()),
    );
    Ok(())
}

/// With `--w`, retraining starts from the true outputs (the trained ones belong to other `w`).
fn truth_outputs(a: &Args, truth: &[Option<Truth>]) -> Vec<Option<([f64; 3], [f64; 12])>> {
    truth
        .iter()
        .map(|t| {
            if a.w.is_some() {
                t.map(|t| (t.0, t.1))
            } else {
                None
            }
        })
        .collect()
}

/// Train the outputs `k` more trials with (9)-(10) on frozen reference vectors (`ε = 0`),
/// `ε'`, `λ'`, `λ_mix` held at their values at the state's `t`.
#[allow(clippy::too_many_arguments)]
fn retrain(
    state: &LearnerState,
    start: &[Option<([f64; 3], [f64; 12])>],
    model: &ArmModel,
    cams: &StereoCameras,
    checker: &SafetyChecker,
    scenario: &Scenario,
    k: usize,
    seed: u64,
) -> Result<Box<dyn Learner>> {
    let mut s = state.clone();
    for (r, t) in s.units.iter_mut().zip(start) {
        if let Some((q, m)) = t {
            r.theta = *q;
            r.a = *m;
        }
    }
    let learn::LearnerConfig::NeuralGas(c) = &mut s.config else {
        bail!("--retrain supports the neural gas only");
    };
    let p = c.params_at(s.steps);
    c.eps = learn::Schedule::new(0.0, 0.0);
    c.eps_prime = learn::Schedule::new(p.eps_prime, p.eps_prime);
    c.lambda = learn::Schedule::new(p.width, p.width);
    c.lambda_prime = learn::Schedule::new(p.width_prime, p.width_prime);
    c.lambda_mix = learn::Schedule::new(p.width_mix, p.width_mix);
    c.scale_lambda_with_n = false;
    let mut net = learn::from_state(s)?;
    println!(
        "retraining {k} trials: eps = 0, eps' = {:.3}, lambda' = {:.3}, lambda_mix = {:.3}",
        p.eps_prime, p.width_prime, p.width_mix
    );
    let mut sampler = TargetSampler::new(scenario.sampler, seed);
    let see = |q: &Vector3<f64>| cams.project_stereo(&model.lamp_position(q)).map(quantise);
    let mut done = 0;
    while done < k {
        let q = sampler.sample(model, checker)?;
        let Some(u) = see(&q) else { continue };
        let rec = net.recall(&u)?;
        let theta0 = net.coarse(&rec);
        let Some(v0) = see(&theta0) else { continue };
        let theta1 = net.fine(&rec, &theta0, &v0)?;
        let Some(v1) = see(&theta1) else { continue };
        net.learn(
            &rec,
            &learn::TrialData {
                theta0,
                v0,
                theta1,
                v1,
            },
        )?;
        done += 1;
    }
    Ok(net)
}
