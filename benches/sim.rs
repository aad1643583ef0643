//! The torso tracking task (issue 4): each hand follows a circle of radius 0.15 m at 0.5 Hz
//! in the frontal plane for 10 s with 1 ms steps, controller in the loop. Prints hand RMS
//! after the first second, max |torque| and steps per second for the whole rollout, then
//! where the time goes (bare Rapier steps vs. the controller), a solver-iteration check and
//! a gain sweep; then criterion cases `sim/<case>/<size>` with throughput in steps.
//!
//! Run: `cargo bench --bench sim`.

#![allow(clippy::print_stdout)] // a bench reports on stdout
#![allow(clippy::unwrap_used)] // a bench aborts on any error
#![allow(missing_docs)] // criterion's macros generate undocumented items

use std::hint::black_box;
use std::time::Instant;

use criterion::{criterion_group, Criterion, Throughput};
use ndarray::Array2;
use primimit::sim::impedance::{control, ControlInput, HandInput};
use primimit::sim::kinematics::Frames;
use primimit::sim::model::Model;
use primimit::sim::{
    Body, DampingMode, Engine, Gains, Record, Rollout, RolloutOptions, Targets, TorsoConfig,
    TorsoSim, N_DOF,
};

const FPS: f64 = 30.0;
const DT_S: f64 = 0.001;
const DURATION_S: f64 = 10.0;

/// The circle task's via-points: radius 0.15 m, 0.5 Hz, frontal (y-z) plane, centred
/// 0.35 m in front of and 0.15 m below each shoulder.
fn circles(sim: &TorsoSim, duration_s: f64) -> [Array2<f64>; 2] {
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n = (duration_s * FPS).round() as usize + 1;
    sim.shoulder_positions().map(|s| {
        Array2::from_shape_fn((n, 3), |(i, k)| {
            let phase = 2.0 * std::f64::consts::PI * 0.5 * i as f64 / FPS;
            let c = [s[0] + 0.35, s[1], s[2] - 0.15];
            [c[0], c[1] + 0.15 * phase.cos(), c[2] + 0.15 * phase.sin()][k]
        })
    })
}

fn task(config: &TorsoConfig, gains: &Gains) -> (Rollout, f64) {
    let mut sim = TorsoSim::new(config).unwrap();
    let [l, r] = circles(&sim, DURATION_S);
    let opts = RolloutOptions::default()
        .rms_after_s(1.0)
        .record(Record::EveryFrame);
    let t0 = Instant::now();
    let out = sim
        .rollout(l.view(), r.view(), FPS, gains, DT_S, &opts)
        .unwrap();
    (out, t0.elapsed().as_secs_f64())
}

fn max_torque(out: &Rollout) -> (f64, &'static str) {
    let (j, t) = out
        .max_abs_torque_nm
        .iter()
        .enumerate()
        .fold(
            (0, 0.0),
            |(bj, bt), (j, &t)| if t > bt { (j, t) } else { (bj, bt) },
        );
    (t, primimit::sim::JOINT_NAMES[j])
}

/// Runs of the whole task per engine; the median rollout time counts.
const RUNS: usize = 5;

fn report() {
    let gains = Gains::default();
    println!("torso tracking task: circle r = 0.15 m, 0.5 Hz, frontal plane, 10 s, dt = 1 ms");
    let mut paths = Vec::new();
    let mut rates = Vec::new();
    for engine in [Engine::Rapier, Engine::Articulated] {
        let config = TorsoConfig::default().engine(engine);
        let mut secs = Vec::new();
        let mut out = None;
        for _ in 0..RUNS {
            let (o, s) = task(&config, &gains);
            secs.push(s);
            out = Some(o);
        }
        let out = out.unwrap();
        secs.sort_by(f64::total_cmp);
        let median = secs[RUNS / 2];
        let (tmax, jmax) = max_torque(&out);
        let sim = TorsoSim::new(&config).unwrap();
        let limit_use = out
            .max_abs_torque_nm
            .iter()
            .zip(sim.torque_limits())
            .map(|(t, l)| t / l)
            .fold(0.0, f64::max);
        println!("  engine {}:", engine.name());
        println!(
            "    hand RMS after 1 s: left {:.2} mm, right {:.2} mm",
            out.tracking_rms_m[0] * 1e3,
            out.tracking_rms_m[1] * 1e3
        );
        println!(
            "    max |torque|: {tmax:.2} N·m ({jmax}); highest fraction of a human limit {:.0} %; clipped steps {}",
            100.0 * limit_use,
            out.clipped_steps
        );
        println!(
            "    whole rollout with controller: {} steps, median of {RUNS} runs {median:.3} s = {:.0} steps/s ({:.0}x real time)",
            out.n_steps,
            out.n_steps as f64 / median,
            DURATION_S / median
        );
        rates.push(out.n_steps as f64 / median);
        paths.push(out.hand_positions.clone());
    }
    println!(
        "  articulated / rapier speed in this run: {:.1}x",
        rates[1] / rates[0]
    );
    // How far apart the two engines' hands are over the same task (same via-points).
    let mut worst = 0.0_f64;
    let mut sum = 0.0;
    let mut count = 0.0;
    for (rapier, articulated) in paths[0].iter().zip(&paths[1]) {
        for (a, b) in rapier.rows().into_iter().zip(articulated.rows()) {
            let d = (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
            worst = worst.max(d);
            sum += d * d;
            count += 1.0;
        }
    }
    println!(
        "  hand paths, articulated vs rapier: RMS difference {:.3} mm, largest {:.3} mm",
        (sum / count).sqrt() * 1e3,
        worst * 1e3
    );

    let config = TorsoConfig::default();
    timing(&config);
    sweep(&config);
    // The same torso for MuJoCo, for benches/python/mujoco_torso.py.
    let path = std::env::temp_dir().join("primimit_torso.xml");
    let mjcf =
        primimit::sim::mjcf::to_mjcf(&Model::new(&Body::default()), gains.joint_damping(), DT_S);
    if std::fs::write(&path, mjcf).is_ok() {
        println!("  MJCF of the same torso written to {}", path.display());
    }
}

/// Where the time goes: bare Rapier steps, controlled steps, the controller alone, and the
/// solver-iteration count.
fn timing(config: &TorsoConfig) {
    let n = 10_000;
    let mut limits = [0.0; N_DOF];
    for engine in [Engine::Rapier, Engine::Articulated] {
        let config = config.clone().engine(engine);
        let mut bare = TorsoSim::new(&config).unwrap();
        let tau = [0.0; N_DOF];
        let t0 = Instant::now();
        for _ in 0..n {
            bare.step_torques(black_box(&tau)).unwrap();
        }
        let bare_s = t0.elapsed().as_secs_f64() / f64::from(n);
        let mut ctl = TorsoSim::new(&config).unwrap();
        let targets = Targets {
            positions: ctl
                .shoulder_positions()
                .map(|s| [s[0] + 0.35, s[1], s[2] - 0.15]),
            velocities: [[0.0; 3]; 2],
        };
        let t0 = Instant::now();
        for _ in 0..n {
            ctl.step(black_box(&targets)).unwrap();
        }
        let ctl_s = t0.elapsed().as_secs_f64() / f64::from(n);
        println!(
            "  per step, {}: bare step (zero torques) {:.1} us ({:.0} steps/s); TorsoSim::step with controller {:.1} us",
            engine.name(),
            bare_s * 1e6,
            1.0 / bare_s,
            ctl_s * 1e6,
        );
        limits = ctl.torque_limits();
    }
    // The controller alone: kinematics, Jacobians, gravity torques and the law.
    let model = Model::new(&Body::default());
    let q = TorsoSim::home_pose();
    let mut frames = Frames::new(&model, &q);
    let gains = Gains::default();
    let g = nalgebra::Vector3::new(0.0, 0.0, -9.81);
    let t0 = Instant::now();
    for _ in 0..n {
        frames.update(&model, black_box(&q));
        let mut gravity = [0.0; N_DOF];
        frames.gravity_torques(&model, &g, &mut gravity);
        let hands = [0, 1].map(|side| {
            let x = frames.hand(&model, side);
            HandInput {
                position: [x.x, x.y, x.z],
                jacobian: frames.arm_jacobian(&model, side),
                ..HandInput::default()
            }
        });
        let input = ControlInput {
            q: &q,
            qd: &[0.0; N_DOF],
            gravity: &gravity,
            torque_limits: &limits,
            hands,
        };
        black_box(control(&gains, &input));
    }
    println!(
        "  controller alone (FK, Jacobians, gravity, law): {:.2} us per step",
        t0.elapsed().as_secs_f64() / f64::from(n) * 1e6
    );
    for iters in [1, 4] {
        let (o, s) = task(&config.clone().solver_iterations(iters), &gains);
        println!(
            "  solver iterations {iters}: {:.0} steps/s, RMS {:.2} / {:.2} mm",
            o.n_steps as f64 / s,
            o.tracking_rms_m[0] * 1e3,
            o.tracking_rms_m[1] * 1e3
        );
    }
}

/// The gain sweep behind the defaults (docs/torso.md).
fn sweep(config: &TorsoConfig) {
    println!("  gain sweep (K N/m, B N·s/m, damper): left RMS mm, max |torque| N·m");
    for (k, b, mode) in [
        (500.0, 40.0, DampingMode::TrackVelocity),
        (1000.0, 60.0, DampingMode::TrackVelocity),
        (2000.0, 80.0, DampingMode::TrackVelocity),
        (2000.0, 40.0, DampingMode::TrackVelocity),
        (2000.0, 160.0, DampingMode::TrackVelocity),
        (4000.0, 120.0, DampingMode::TrackVelocity),
        (2000.0, 80.0, DampingMode::Absolute),
    ] {
        let g = Gains::builder()
            .hand_stiffness(k)
            .hand_damping(b)
            .damping_mode(mode)
            .build()
            .unwrap();
        let (o, _) = task(config, &g);
        println!(
            "    K {k:>6.0}  B {b:>5.0}  {mode:?}: {:.2} mm, {:.2} N·m",
            o.tracking_rms_m[0] * 1e3,
            max_torque(&o).0
        );
    }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("sim");
    group.sample_size(10);
    let steps = 1000_u64;
    group.throughput(Throughput::Elements(steps));
    for engine in [Engine::Rapier, Engine::Articulated] {
        let config = TorsoConfig::default().engine(engine);
        group.bench_function(format!("rollout_circle/{}/{steps}", engine.name()), |bch| {
            let mut sim = TorsoSim::new(&config).unwrap();
            let [l, r] = circles(&sim, 1.0);
            let opts = RolloutOptions::default().record(Record::Nothing);
            let gains = Gains::default();
            bch.iter(|| {
                sim.reset();
                sim.rollout(l.view(), r.view(), FPS, &gains, DT_S, &opts)
                    .unwrap()
            });
        });
        group.bench_function(format!("bare_step/{}/{steps}", engine.name()), |bch| {
            let mut sim = TorsoSim::new(&config).unwrap();
            let tau = [0.0; N_DOF];
            bch.iter(|| {
                sim.reset();
                for _ in 0..steps {
                    sim.step_torques(black_box(&tau)).unwrap();
                }
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench);

fn main() {
    report();
    benches();
    Criterion::default().configure_from_args().final_summary();
}
