//! The Rerun logger behind [`super::Viz`].

use super::VizConfig;
use crate::experiment::TrialObserver;
use crate::camera::{PinholeCamera, StereoCameras};
use crate::experiment::output::Averages;
use crate::experiment::{Stage, TrialRecord};
use crate::learn::Learner;
use crate::rig::Rig;
use crate::robot::{ArmModel, Joints, Primitive};
use crate::safety::SafetyChecker;
use crate::scenario::{Event, Scenario};
use nalgebra::{Isometry3, Point3, Vector2, Vector3, Vector4};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, Horizontal, SelectionPanel, Spatial2DView, Spatial3DView, Tabs,
    TextLogView, TimePanel, TimeSeriesView, Vertical,
};
use rerun::components::{FillMode, Radius, ViewCoordinates};
use rerun::{
    Boxes3D, Capsules3D, Color, Cylinders3D, Ellipsoids3D, Image, LineStrips2D, LineStrips3D,
    Pinhole, Points2D, Points3D, Quaternion, RecordingStream, Scalars, SeriesLines, SeriesPoints,
    TextLog, Transform3D,
};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// The timeline everything is logged on.
pub const TIMELINE: &str = "trial";

/// Half a pixel: the crate's pixel centres are integer, Rerun's at +0.5.
const HALF_PX: f64 = 0.5;

/// Distance (m) at which the viewer draws the image plane of a camera's frustum.
const IMAGE_PLANE_M: f32 = 0.6;

/// The region (m) the unbounded safety zones are clipped to for display.
const DISPLAY_MIN: [f64; 3] = [-1.2, -1.6, -0.05];
const DISPLAY_MAX: [f64; 3] = [2.0, 1.6, 1.9];

const TARGET_COLOR: [u8; 3] = [230, 40, 40];
const LAMP_COLOR: [u8; 3] = [255, 200, 0];
const NETWORK_COLOR: [u8; 3] = [40, 110, 230];
const LATTICE_COLOR: [u8; 3] = [120, 160, 230];
const ARM_COLOR: [u8; 3] = [190, 190, 200];

/// Logs a run to Rerun (see the module documentation for the entity paths).
pub struct Viz {
    rec: RecordingStream,
    config: VizConfig,
    /// The `.rrd` file, for `save`.
    file: Option<PathBuf>,
    trials: usize,
    fine_moves: usize,
    snapshots: Vec<usize>,
    /// Texts of the scenario's timed disturbances, by trial.
    schedule: BTreeMap<usize, Vec<String>>,
    /// The camera poses and focal lengths last logged.
    cameras: [Option<(Isometry3<f64>, f64, f64)>; 2],
    /// The arm's shape names last logged (labels and colours go out when they change).
    shape_names: Vec<String>,
    /// The viz's own random stream (sensor noise of the rendered images), so that the run's
    /// streams stay untouched.
    rng: ChaCha8Rng,
    failed: usize,
    log_errors: usize,
    first_error: Option<String>,
}

impl std::fmt::Debug for Viz {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Viz")
            .field("config", &self.config)
            .field("file", &self.file)
            .finish_non_exhaustive()
    }
}

fn rgb(c: [u8; 3]) -> Color {
    Color::from_rgb(c[0], c[1], c[2])
}

fn f3(p: &Point3<f64>) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

fn v3(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn px(uv: &Vector2<f64>) -> [f32; 2] {
    [(uv.x + HALF_PX) as f32, (uv.y + HALF_PX) as f32]
}

fn quat(iso: &Isometry3<f64>) -> Quaternion {
    let q = iso.rotation.coords; // i, j, k, w
    Quaternion::from_xyzw([q.x as f32, q.y as f32, q.z as f32, q.w as f32])
}

fn camera_entity(k: usize) -> String {
    format!("world/camera{k}")
}

fn stage_name(s: Stage) -> String {
    match s {
        Stage::Target => "target".into(),
        Stage::Coarse => "coarse".into(),
        Stage::Fine(n) => format!("fine{n}"),
    }
}

/// The viewer layout: the 3-D scene and the error curves on the left, the two camera images
/// (Fig. 6) on the right; the time panel on the `trial` timeline, following the latest trial
/// (live: as it comes; a saved run: opens at its end), played back at 50 trials a second. The
/// side panels start collapsed (the buttons at the top right open them).
pub fn blueprint() -> Blueprint {
    let left = Vertical::new([
        Spatial3DView::new("arm, cameras, network")
            .with_origin("/world")
            .into(),
        Tabs::new([
            TimeSeriesView::new("error (mm)")
                .with_origin("/error")
                .into(),
            TimeSeriesView::new("failed trials")
                .with_origin("/failed")
                .into(),
            TextLogView::new("events").with_origin("/log").into(),
        ])
        .into(),
    ]);
    let right = Vertical::new([
        Spatial2DView::new("camera 0: (w1, w2)")
            .with_origin("/world/camera0")
            .into(),
        Spatial2DView::new("camera 1: (w3, w4)")
            .with_origin("/world/camera1")
            .into(),
    ]);
    Blueprint::new(Horizontal::new([left.into(), right.into()]))
        .with_time_panel(
            TimePanel::new()
                .with_timeline(TIMELINE)
                .with_play_state(PlayState::Following)
                .with_fps(50.0),
        )
        .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
}

/// The texts of a scenario's timed disturbances, by the trial they start or end at.
fn schedule(events: &[Event]) -> BTreeMap<usize, Vec<String>> {
    let mut s: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    let mut put = |t: usize, text: String| s.entry(t).or_default().push(text);
    for ev in events {
        match ev {
            // Logged when the experiment applies it (on_event).
            Event::Segment { .. } => {}
            Event::CameraDrift {
                camera,
                from_trial,
                to_trial,
                rotation_deg,
                translation_mm,
                focal_scale,
            } => {
                put(
                    *from_trial,
                    format!(
                        "camera {camera} drift starts: to rotation {rotation_deg:?} deg, translation {translation_mm:?} mm, focal x{focal_scale} by trial {to_trial}"
                    ),
                );
                if to_trial > from_trial {
                    put(
                        *to_trial,
                        format!("camera {camera} drift complete (it stays)"),
                    );
                }
            }
            Event::EncoderDrift {
                joint,
                from_trial,
                to_trial,
                offset_deg,
            } => {
                put(
                    *from_trial,
                    format!(
                        "encoder {joint} drift starts: to {offset_deg:+} deg by trial {to_trial}"
                    ),
                );
                if to_trial > from_trial {
                    put(
                        *to_trial,
                        format!("encoder {joint} drift complete (it stays)"),
                    );
                }
            }
            Event::Noise {
                from_trial,
                to_trial,
                sigma,
            } => {
                put(*from_trial, format!("sensor noise sigma {sigma} starts"));
                if let Some(to) = to_trial {
                    put(to + 1, format!("sensor noise sigma {sigma} ends"));
                }
            }
            Event::Reflex {
                camera,
                from_trial,
                to_trial,
                pixel,
                intensity,
            } => {
                put(
                    *from_trial,
                    format!("reflex on camera {camera} at {pixel:?} ({intensity}) starts"),
                );
                if let Some(to) = to_trial {
                    put(
                        to + 1,
                        format!("reflex on camera {camera} at {pixel:?} ends"),
                    );
                }
            }
            Event::Dimming {
                from_trial,
                to_trial,
                factor,
            } => {
                put(*from_trial, format!("lamp dimming x{factor} starts"));
                if let Some(to) = to_trial {
                    put(to + 1, format!("lamp dimming x{factor} ends"));
                }
            }
        }
    }
    s
}

/// Split a polyline into the runs of points inside a region.
fn clip(
    points: impl IntoIterator<Item = Point3<f64>>,
    inside: impl Fn(&Point3<f64>) -> bool,
) -> Vec<Vec<[f32; 3]>> {
    let mut strips = Vec::new();
    let mut cur: Vec<[f32; 3]> = Vec::new();
    for p in points {
        if inside(&p) {
            cur.push(f3(&p));
        } else if !cur.is_empty() {
            if cur.len() > 1 {
                strips.push(std::mem::take(&mut cur));
            }
            cur.clear();
        }
    }
    if cur.len() > 1 {
        strips.push(cur);
    }
    strips
}

/// Wire lines of the workspace (a sphere segment cut at `x >= min_x`, `z >= min_z`).
fn workspace_lines(safety: &SafetyChecker) -> Vec<Vec<[f32; 3]>> {
    let w = safety.workspace().0;
    let c = Point3::from(w.centre);
    let r = w.radius;
    let inside = |p: &Point3<f64>| p.x >= w.min_x - 1e-9 && p.z >= w.min_z - 1e-9;
    let n = 96;
    let circle = |centre: Point3<f64>, a: Vector3<f64>, b: Vector3<f64>, rad: f64| {
        (0..=n).map(move |i| {
            let phi = std::f64::consts::TAU * i as f64 / n as f64;
            centre + (a * phi.cos() + b * phi.sin()) * rad
        })
    };
    let mut strips = Vec::new();
    // Meridians (through the poles) every 20 degrees and parallels every 20 degrees.
    for m in 0..9 {
        let az = (m as f64 * 20.0).to_radians();
        let a = Vector3::new(az.cos(), az.sin(), 0.0);
        strips.extend(clip(circle(c, a, Vector3::z(), r), inside));
    }
    for l in -4..=4 {
        let el = (l as f64 * 20.0).to_radians();
        let centre = c + Vector3::z() * (r * el.sin());
        strips.extend(clip(
            circle(centre, Vector3::x(), Vector3::y(), r * el.cos()),
            inside,
        ));
    }
    // The two cut faces' rims.
    let dx = w.min_x - c.x;
    if dx.abs() < r {
        let centre = Point3::new(w.min_x, c.y, c.z);
        strips.extend(clip(
            circle(centre, Vector3::y(), Vector3::z(), (r * r - dx * dx).sqrt()),
            |p| p.z >= w.min_z - 1e-9,
        ));
    }
    let dz = w.min_z - c.z;
    if dz.abs() < r {
        let centre = Point3::new(c.x, c.y, w.min_z);
        strips.extend(clip(
            circle(centre, Vector3::x(), Vector3::y(), (r * r - dz * dz).sqrt()),
            |p| p.x >= w.min_x - 1e-9,
        ));
    }
    strips
}

/// The point nearest to both viewing rays of `w` (two cameras), if the rays are not parallel
/// and it lies in front of both.
fn triangulate(cams: [&PinholeCamera; 2], w: &Vector4<f64>) -> Option<Point3<f64>> {
    let o0 = cams[0].position();
    let o1 = cams[1].position();
    let d0 = cams[0].ray_direction(&Vector2::new(w[0], w[1]));
    let d1 = cams[1].ray_direction(&Vector2::new(w[2], w[3]));
    let r = o0 - o1;
    let b = d0.dot(&d1);
    let denom = 1.0 - b * b;
    if denom < 1e-9 {
        return None;
    }
    let d = d0.dot(&r);
    let e = d1.dot(&r);
    let s = (b * e - d) / denom;
    let t = (e - b * d) / denom;
    (s > 0.0 && t > 0.0).then(|| Point3::from(((o0 + d0 * s).coords + (o1 + d1 * t).coords) * 0.5))
}

impl Viz {
    /// A logger on an open recording stream (`file`: the `.rrd` it writes, if any).
    pub fn new(rec: RecordingStream, config: VizConfig, file: Option<PathBuf>) -> Self {
        Viz {
            rec,
            config,
            file,
            trials: 0,
            fine_moves: 0,
            snapshots: Vec::new(),
            schedule: BTreeMap::new(),
            cameras: [None, None],
            shape_names: Vec::new(),
            rng: ChaCha8Rng::seed_from_u64(0x5EE_DA7A),
            failed: 0,
            log_errors: 0,
            first_error: None,
        }
    }

    /// The recording stream (e.g. to log more).
    pub fn stream(&self) -> &RecordingStream {
        &self.rec
    }

    /// The `.rrd` file written (`save` only).
    pub fn file(&self) -> Option<&std::path::Path> {
        self.file.as_deref()
    }

    /// Wait until everything logged so far is written or sent. Returns false if a viewer did
    /// not take it within 10 s.
    pub fn flush(&self) -> bool {
        let r = if self.file.is_some() {
            self.rec.flush_blocking()
        } else {
            self.rec
                .flush_with_timeout(std::time::Duration::from_secs(10))
        };
        match r {
            Ok(()) => true,
            Err(e) => {
                eprintln!("rerun: flush: {e}");
                false
            }
        }
    }

    fn put<A: rerun::AsComponents + ?Sized>(&mut self, path: &str, a: &A) {
        if let Err(e) = self.rec.log(path, a) {
            self.log_errors += 1;
            self.first_error
                .get_or_insert_with(|| format!("{path}: {e}"));
        }
    }

    fn put_static<A: rerun::AsComponents + ?Sized>(&mut self, path: &str, a: &A) {
        if let Err(e) = self.rec.log_static(path, a) {
            self.log_errors += 1;
            self.first_error
                .get_or_insert_with(|| format!("{path}: {e}"));
        }
    }

    /// The scene that does not move: axes, table, safety zones, workspace, plot styles.
    fn log_static_scene(&mut self, safety: &SafetyChecker) {
        self.put_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP());
        let table = safety.config().table;
        self.put_static(
            "world/table",
            &Boxes3D::from_mins_and_sizes(
                [[
                    table.x[0] as f32,
                    table.y[0] as f32,
                    (table.top_z - 0.03) as f32,
                ]],
                [[
                    (table.x[1] - table.x[0]) as f32,
                    (table.y[1] - table.y[0]) as f32,
                    0.03,
                ]],
            )
            .with_fill_mode(FillMode::Solid)
            .with_colors([Color::from_unmultiplied_rgba(150, 110, 70, 255)]),
        );
        let zones = safety.zones();
        let (mut mins, mut sizes, mut labels) = (Vec::new(), Vec::new(), Vec::new());
        for z in &zones {
            let lo: [f64; 3] =
                std::array::from_fn(|i| z.min[i].clamp(DISPLAY_MIN[i], DISPLAY_MAX[i]));
            let hi: [f64; 3] =
                std::array::from_fn(|i| z.max[i].clamp(DISPLAY_MIN[i], DISPLAY_MAX[i]));
            if (0..3).any(|i| hi[i] - lo[i] <= 0.0) {
                continue;
            }
            mins.push(lo.map(|x| x as f32));
            sizes.push(std::array::from_fn::<f32, 3, _>(|i| (hi[i] - lo[i]) as f32));
            labels.push(z.name.clone());
        }
        self.put_static(
            "world/safety",
            &Boxes3D::from_mins_and_sizes(mins, sizes)
                .with_labels(labels)
                .with_colors([Color::from_unmultiplied_rgba(230, 60, 60, 160)])
                .with_fill_mode(FillMode::MajorWireframe),
        );
        self.put_static(
            "world/workspace",
            &LineStrips3D::new(workspace_lines(safety))
                .with_colors([Color::from_unmultiplied_rgba(60, 180, 90, 120)])
                .with_radii([Radius::new_ui_points(0.5)]),
        );
        // Plot styles of the error curves: raw errors as dots, averages as lines.
        let fine = self.fine_moves;
        for n in 0..=fine {
            let name = if n == 0 {
                "coarse".to_string()
            } else {
                format!("fine{n}")
            };
            let color = curve_color(n, fine);
            self.put_static(
                &format!("error/raw/{name}"),
                &SeriesPoints::new()
                    .with_names([format!("{name} (raw)")])
                    .with_colors([color])
                    .with_marker_sizes([1.0]),
            );
            self.put_static(
                &format!("error/avg/{name}"),
                &SeriesLines::new()
                    .with_names([format!("{name} (average)")])
                    .with_colors([color])
                    .with_widths([if n == 1 { 3.0 } else { 1.5 }]),
            );
        }
        self.put_static(
            "failed/total",
            &SeriesLines::new().with_names(["failed trials"]),
        );
    }

    /// Each camera as a pinhole with its pose (re-logged only when it changed).
    fn log_cameras(&mut self, cams: &StereoCameras) {
        for k in 0..2 {
            let c = cams.camera(k);
            let now = (c.camera_to_world, c.fx, c.fy);
            if let Some(last) = &self.cameras[k] {
                let same = (last.0.translation.vector - now.0.translation.vector).norm() < 1e-9
                    && last.0.rotation.angle_to(&now.0.rotation) < 1e-9
                    && (last.1 - now.1).abs() < 1e-9
                    && (last.2 - now.2).abs() < 1e-9;
                if same {
                    continue;
                }
            }
            self.cameras[k] = Some(now);
            let path = camera_entity(k);
            self.put(
                &path,
                &Transform3D::from_translation_rotation(
                    v3(&c.camera_to_world.translation.vector),
                    quat(&c.camera_to_world),
                ),
            );
            self.put(
                &path,
                &Pinhole::new([
                    [c.fx as f32, 0.0, 0.0],
                    [0.0, c.fy as f32, 0.0],
                    [(c.cx + HALF_PX) as f32, (c.cy + HALF_PX) as f32, 1.0],
                ])
                .with_resolution([c.width as f32, c.height as f32])
                .with_camera_xyz(ViewCoordinates::RDF)
                .with_image_plane_distance(IMAGE_PLANE_M),
            );
        }
    }

    /// The arm's collision shapes at the link poses of `q`.
    fn log_arm(&mut self, model: &ArmModel, q: &Joints) {
        let poses = model.link_poses(q);
        let names: Vec<String> = model.shapes().iter().map(|s| s.name.clone()).collect();
        let fresh = names != self.shape_names;
        #[derive(Default)]
        struct Batch {
            pos: Vec<[f32; 3]>,
            rot: Vec<Quaternion>,
            a: Vec<f32>,
            b: Vec<f32>,
            half: Vec<[f32; 3]>,
            labels: Vec<String>,
            colors: Vec<Color>,
        }
        let (mut boxes, mut cyl, mut cap, mut sph) = (
            Batch::default(),
            Batch::default(),
            Batch::default(),
            Batch::default(),
        );
        for s in model.shapes() {
            let world = poses[s.link] * s.local;
            let t = world.translation.vector;
            let color = link_color(s.link);
            let (batch, pos) = match s.primitive {
                Primitive::Cuboid { half_extents: h } => {
                    boxes.half.push(h.map(|x| x as f32));
                    (&mut boxes, v3(&t))
                }
                Primitive::Cylinder {
                    radius,
                    half_length,
                } => {
                    cyl.a.push(2.0 * half_length as f32);
                    cyl.b.push(radius as f32);
                    (&mut cyl, v3(&t))
                }
                Primitive::Capsule {
                    radius,
                    half_length,
                } => {
                    // Rerun's capsule starts at its origin and runs along +z.
                    cap.a.push(2.0 * half_length as f32);
                    cap.b.push(radius as f32);
                    let start = world * Point3::new(0.0, 0.0, -half_length);
                    (&mut cap, f3(&start))
                }
                Primitive::Sphere { radius } => {
                    sph.half.push([radius as f32; 3]);
                    (&mut sph, v3(&t))
                }
            };
            batch.pos.push(pos);
            batch.rot.push(quat(&world));
            batch.labels.push(s.name.clone());
            batch.colors.push(color);
        }
        let mut b =
            Boxes3D::from_centers_and_half_sizes(boxes.pos, boxes.half).with_quaternions(boxes.rot);
        let mut c = Cylinders3D::from_lengths_and_radii(cyl.a, cyl.b)
            .with_centers(cyl.pos)
            .with_quaternions(cyl.rot);
        let mut p = Capsules3D::from_lengths_and_radii(cap.a, cap.b)
            .with_translations(cap.pos)
            .with_quaternions(cap.rot);
        let mut e =
            Ellipsoids3D::from_centers_and_half_sizes(sph.pos, sph.half).with_quaternions(sph.rot);
        if fresh {
            // Labels, colours and fill mode stay until the shapes change (latest-at).
            b = b
                .with_labels(boxes.labels)
                .with_colors(boxes.colors)
                .with_fill_mode(FillMode::Solid)
                .with_show_labels(false);
            c = c
                .with_labels(cyl.labels)
                .with_colors(cyl.colors)
                .with_fill_mode(FillMode::Solid)
                .with_show_labels(false);
            p = p
                .with_labels(cap.labels)
                .with_colors(cap.colors)
                .with_fill_mode(FillMode::Solid)
                .with_show_labels(false);
            e = e
                .with_labels(sph.labels)
                .with_colors(sph.colors)
                .with_fill_mode(FillMode::Solid)
                .with_show_labels(false);
            self.shape_names = names;
        }
        self.put("world/arm/boxes", &b);
        self.put("world/arm/cylinders", &c);
        self.put("world/arm/capsules", &p);
        self.put("world/arm/spheres", &e);
    }

    /// The reference vectors on both image planes (Fig. 6) and triangulated in 3-D; the SOM's
    /// lattice edges.
    fn log_network(&mut self, learner: &dyn Learner, cams: &StereoCameras) {
        let w = learner.reference_vectors();
        let edges = learner.lattice_edges();
        for k in 0..2 {
            let pts: Vec<[f32; 2]> = w
                .iter()
                .map(|w| px(&Vector2::new(w[2 * k], w[2 * k + 1])))
                .collect();
            let path = format!("{}/network", camera_entity(k));
            if let Some(edges) = &edges {
                let strips: Vec<[[f32; 2]; 2]> =
                    edges.iter().map(|&(a, b)| [pts[a], pts[b]]).collect();
                self.put(
                    &format!("{path}/lattice"),
                    &LineStrips2D::new(strips)
                        .with_colors([rgb(LATTICE_COLOR)])
                        .with_radii([Radius::new_ui_points(0.5)]),
                );
            }
            self.put(
                &path,
                &Points2D::new(pts)
                    .with_colors([rgb(NETWORK_COLOR)])
                    .with_radii([Radius::new_ui_points(2.5)]),
            );
        }
        let cam = [cams.camera(0), cams.camera(1)];
        let p3: Vec<Option<[f32; 3]>> = w
            .iter()
            .map(|w| triangulate(cam, w).map(|p| f3(&p)))
            .collect();
        self.put(
            "world/network",
            &Points3D::new(p3.iter().flatten().copied())
                .with_colors([rgb(NETWORK_COLOR)])
                .with_radii([Radius::new_ui_points(2.0)]),
        );
        if let Some(edges) = &edges {
            let strips: Vec<[[f32; 3]; 2]> = edges
                .iter()
                .filter_map(|&(a, b)| Some([p3[a]?, p3[b]?]))
                .collect();
            self.put(
                "world/network/lattice",
                &LineStrips3D::new(strips)
                    .with_colors([rgb(LATTICE_COLOR)])
                    .with_radii([Radius::new_ui_points(0.5)]),
            );
        }
    }

    /// Both cameras' rendered frames with the arm at `q`.
    fn log_images(&mut self, model: &ArmModel, q: &Joints, cams: &StereoCameras) {
        let lamp = model.lamp_position(q);
        for k in 0..2 {
            let frame = cams.render_full(k, model, q, &lamp, true, &mut self.rng);
            self.put(
                &format!("{}/image", camera_entity(k)),
                &Image::from_l8(frame.data, [frame.width, frame.height]),
            );
        }
    }

    /// Target and lamp positions of a trial, in 3-D and on both image planes.
    fn log_positions(&mut self, rec: &TrialRecord, cams: &StereoCameras) {
        let target = rec.target;
        let lamps: Vec<(String, Point3<f64>)> = rec
            .moves
            .iter()
            .filter(|m| m.stage != Stage::Target)
            .map(|m| (stage_name(m.stage), m.lamp))
            .collect();
        // Orange after the coarse move, then lighter yellow with each fine move.
        let colors: Vec<Color> = (0..lamps.len())
            .map(|i| {
                let f = i as f32 / self.fine_moves.max(1) as f32;
                Color::from_rgb(255, (130.0 + 110.0 * f) as u8, (140.0 * f) as u8)
            })
            .collect();
        self.put(
            "world/target",
            &Points3D::new(target.iter().map(f3))
                .with_colors([rgb(TARGET_COLOR)])
                .with_radii([0.012]),
        );
        self.put(
            "world/lamp",
            &Points3D::new(lamps.iter().map(|(_, p)| f3(p)))
                .with_colors(colors.clone())
                .with_radii([0.008])
                .with_labels(lamps.iter().map(|(n, _)| n.clone()))
                .with_show_labels(false),
        );
        let path3: Vec<[f32; 3]> = lamps.iter().map(|(_, p)| f3(p)).collect();
        self.put(
            "world/lamp/path",
            &LineStrips3D::new((path3.len() > 1).then_some(path3))
                .with_colors([rgb(LAMP_COLOR)])
                .with_radii([Radius::new_ui_points(1.0)]),
        );
        for k in 0..2 {
            let cam = cams.camera(k);
            let base = camera_entity(k);
            // The target as the cameras saw it (what the network was given).
            let seen: Vec<[f32; 2]> = rec
                .u_target
                .iter()
                .map(|u| px(&Vector2::new(u[2 * k], u[2 * k + 1])))
                .collect();
            self.put(
                &format!("{base}/target"),
                &Points2D::new(seen)
                    .with_colors([rgb(TARGET_COLOR)])
                    .with_radii([Radius::new_ui_points(5.0)]),
            );
            let proj: Vec<(String, [f32; 2], Color)> = lamps
                .iter()
                .zip(&colors)
                .filter_map(|((n, p), c)| Some((n.clone(), px(&cam.project_unbounded(p)?), *c)))
                .collect();
            self.put(
                &format!("{base}/lamp"),
                &Points2D::new(proj.iter().map(|(_, p, _)| *p))
                    .with_colors(proj.iter().map(|(_, _, c)| *c))
                    .with_radii([Radius::new_ui_points(3.0)])
                    .with_labels(proj.iter().map(|(n, _, _)| n.clone()))
                    .with_show_labels(false),
            );
            let strip: Vec<[f32; 2]> = proj.iter().map(|(_, p, _)| *p).collect();
            self.put(
                &format!("{base}/lamp/path"),
                &LineStrips2D::new((strip.len() > 1).then_some(strip))
                    .with_colors([rgb(LAMP_COLOR)])
                    .with_radii([Radius::new_ui_points(1.0)]),
            );
        }
    }

    fn log_scalars(&mut self, rec: &TrialRecord, averages: &Averages) {
        if rec.ok() {
            if let Some(c) = rec.coarse_mm {
                self.put("error/raw/coarse", &Scalars::single(c));
            }
            for (n, f) in rec.fine_mm.iter().enumerate() {
                if let Some(f) = f {
                    self.put(&format!("error/raw/fine{}", n + 1), &Scalars::single(*f));
                }
            }
        }
        if let Some(c) = averages.coarse {
            self.put("error/avg/coarse", &Scalars::single(c));
        }
        for (n, f) in averages.fine.iter().enumerate() {
            if let Some(f) = f {
                self.put(&format!("error/avg/fine{}", n + 1), &Scalars::single(*f));
            }
        }
        self.put("failed/total", &Scalars::single(self.failed as f64));
    }

    fn network_due(&self, t: usize) -> bool {
        t <= 1
            || t == self.trials
            || self.snapshots.contains(&t)
            || (self.config.network_every > 0 && t.is_multiple_of(self.config.network_every))
    }

    fn images_due(&self, t: usize) -> bool {
        self.config.image_every > 0 && (t <= 1 || t.is_multiple_of(self.config.image_every))
    }
}

fn curve_color(n: usize, fine: usize) -> Color {
    if n == 0 {
        return Color::from_rgb(90, 90, 90);
    }
    // Fine moves from red (1, the paper's bold curve) to blue (K).
    let f = if fine > 1 {
        (n - 1) as f32 / (fine - 1) as f32
    } else {
        0.0
    };
    Color::from_rgb(
        (220.0 * (1.0 - f) + 40.0 * f) as u8,
        (50.0 + 80.0 * f) as u8,
        (40.0 * (1.0 - f) + 220.0 * f) as u8,
    )
}

fn link_color(link: usize) -> Color {
    match link {
        8 => rgb(LAMP_COLOR),
        7 => Color::from_rgb(120, 120, 130),
        _ if link.is_multiple_of(2) => rgb(ARM_COLOR),
        _ => Color::from_rgb(160, 165, 180),
    }
}

impl TrialObserver for Viz {
    fn on_start(
        &mut self,
        scn: &Scenario,
        rig: &dyn Rig,
        cams: &StereoCameras,
        learner: Option<&dyn Learner>,
    ) {
        self.trials = scn.trials;
        self.fine_moves = scn.fine_moves;
        self.snapshots = scn.snapshots.clone();
        self.schedule = schedule(&scn.events);
        self.rec.set_time_sequence(TIMELINE, 0);
        self.log_static_scene(rig.safety());
        self.log_cameras(cams);
        let rest = crate::robot::rest_pose();
        self.log_arm(rig.model(), &rest);
        if let Some(net) = learner {
            self.log_network(net, cams);
        }
        if self.images_due(0) {
            self.log_images(rig.model(), &rest, cams);
        }
        self.put(
            "log/events",
            &TextLog::new(format!(
                "{}: {} trials, {} fine moves, rig {}, learner {}",
                scn.name,
                scn.trials,
                scn.fine_moves,
                rig.name(),
                learner
                    .map(|l| format!("{} units", l.unit_count()))
                    .unwrap_or_else(|| "none (oracle)".into())
            ))
            .with_level(rerun::TextLogLevel::INFO),
        );
    }

    fn on_trial(
        &mut self,
        rec: &TrialRecord,
        averages: &Averages,
        rig: &dyn Rig,
        cams: &StereoCameras,
        learner: Option<&dyn Learner>,
    ) {
        let t = rec.trial;
        self.rec.set_time_sequence(TIMELINE, t as i64);
        if let Some(texts) = self.schedule.get(&t).cloned() {
            for text in texts {
                self.put(
                    "log/events",
                    &TextLog::new(text).with_level(rerun::TextLogLevel::INFO),
                );
            }
        }
        if !rec.ok() {
            self.failed += 1;
            let text = if rec.detail.is_empty() {
                format!("trial {t}: {}", rec.status)
            } else {
                format!("trial {t}: {}: {}", rec.status, rec.detail)
            };
            self.put(
                "log/failures",
                &TextLog::new(text).with_level(rerun::TextLogLevel::WARN),
            );
        }
        self.log_scalars(rec, averages);
        self.log_cameras(cams);
        self.log_positions(rec, cams);
        if let Some(last) = rec.moves.last() {
            self.log_arm(rig.model(), &last.joints);
            if self.images_due(t) {
                self.log_images(rig.model(), &last.joints, cams);
            }
        }
        if let Some(net) = learner
            && self.network_due(t)
        {
            self.log_network(net, cams);
        }
    }

    fn on_event(&mut self, t: usize, text: &str) {
        self.rec.set_time_sequence(TIMELINE, t as i64);
        self.put(
            "log/events",
            &TextLog::new(format!("trial {t}: {text}")).with_level(rerun::TextLogLevel::WARN),
        );
    }

    fn on_finish(&mut self, _averages: &Averages) {
        if !self.flush() && self.file.is_none() {
            // The viewer went away: dropping the stream would wait for it for ever (Rerun's
            // gRPC sink retries without end). Leave the stream behind so the run can finish.
            eprintln!("rerun: the viewer did not take the data; giving up on it");
            std::mem::forget(self.rec.clone());
        }
        if let Some(e) = &self.first_error {
            eprintln!(
                "rerun: {} log call(s) failed, the first: {e}",
                self.log_errors
            );
        }
    }
}
