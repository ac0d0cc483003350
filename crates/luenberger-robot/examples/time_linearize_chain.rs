//! Times the linearization of serial chains of 10…1000 revolute links (issue #16): the URDF
//! load alone, the linearization of a loaded model, and the whole call with the URDF parsed from
//! text (parse, model, workspace, linearization); each as the best wall time of a number of runs
//! and as the process CPU time per run over them (from `/proc/self/stat`, 10 ms ticks, so the
//! loaded shared machine's other jobs do not count; from 96 joints `linearize` runs on rayon's
//! threads, so its CPU time can exceed the wall time), then the log-log slopes of the CPU times
//! between consecutive sizes. The chain is the one of `tools/bench_python.py`
//! (axes alternating z and y, 0.1 m apart, 1 kg links, damping 0.1), at `q_i = 0.3 sin i`.
//!
//! Run: `cargo run --release -p luenberger-robot --example time_linearize_chain -- [LINKS...]`
//! (default 10 30 100 300 1000; `--json`: one JSON record per size instead of the table, for
//! `tools/bench_scaling.py`). With `--once LINKS` it makes one whole call and exits, for a
//! peak-memory measurement (`/usr/bin/time -v`). With `--dense LINKS` it times, once, the dense
//! derivatives `aba_derivatives` (CRBA, Cholesky inverse, two `n × n` products: what
//! `linearize` ran before the `O(n²)` path) on the same chain, the first call and then the
//! best of repeated calls, beside `linearize`, for a same-run comparison.

use luenberger_robot::dynamics::derivatives::aba_derivatives;
use luenberger_robot::{linearize, load_urdf, Damping, LinearizeOptions, ModelOptions, Workspace};
use nalgebra::DVector;
use std::time::Instant;

fn chain_urdf(links: usize) -> String {
    let mut s = String::from("<robot name=\"chain\">\n<link name=\"base\"/>\n");
    let mut parent = "base".to_string();
    for i in 1..=links {
        let axis = if i % 2 == 1 { "0 0 1" } else { "0 1 0" };
        s.push_str(&format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"0 0 0.05\"/><mass value=\"1\"/>\
             <inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.005\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n\
             <joint name=\"j{i}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"0 0 0.1\"/><axis xyz=\"{axis}\"/>\
             <limit lower=\"-3\" upper=\"3\" effort=\"100\" velocity=\"10\"/><dynamics damping=\"0.1\"/></joint>\n"
        ));
        parent = format!("l{i}");
    }
    s.push_str("</robot>\n");
    s
}

/// User + system CPU time of this process (Linux `/proc/self/stat`, clock ticks of 10 ms).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").expect("Linux /proc");
    // Fields after the parenthesized command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')').expect("stat format") + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap();
    ticks / 100.0
}

/// Best wall time and CPU time per run of `f`, over at least `reps` runs and about 0.5 s (the
/// CPU clock is read only before and after the timed runs).
fn time<F: FnMut()>(reps: usize, mut f: F) -> (f64, f64) {
    let t = Instant::now();
    f();
    let first = t.elapsed().as_secs_f64();
    let runs = ((0.5 / first) as usize).clamp(reps, 20_000);
    let mut best = first;
    let cpu0 = cpu_seconds();
    for _ in 0..runs {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed().as_secs_f64());
    }
    (best, (cpu_seconds() - cpu0) / runs as f64)
}

fn q0(n: usize) -> DVector<f64> {
    DVector::from_fn(n, |i, _| 0.3 * (i as f64).sin())
}

/// One whole call: parse, model, workspace, linearization. Returns the state count.
fn whole_call(urdf: &str) -> usize {
    let model = load_urdf(urdf, &ModelOptions::default()).expect("the chain loads");
    let mut ws = Workspace::new(&model);
    let lin = linearize(&model, &mut ws, &q0(model.dof()), &LinearizeOptions::default()).expect("linearizes");
    lin.system.a().nrows()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(i) = args.iter().position(|a| a == "--once") {
        let links: usize = args.get(i + 1).and_then(|s| s.parse().ok()).expect("--once LINKS");
        let urdf = chain_urdf(links);
        let t = Instant::now();
        let states = whole_call(&urdf);
        println!("{{\"links\": {links}, \"states\": {states}, \"whole_s\": {}}}", t.elapsed().as_secs_f64());
        return;
    }
    if let Some(i) = args.iter().position(|a| a == "--dense") {
        let links: usize = args.get(i + 1).and_then(|s| s.parse().ok()).expect("--dense LINKS");
        let model = load_urdf(&chain_urdf(links), &ModelOptions::default()).expect("the chain loads");
        let mut ws = Workspace::new(&model);
        let n = model.dof();
        let tau = luenberger_robot::dynamics::gravity::gravity(&model, &mut ws, &q0(n)).expect("gravity");
        let q = q0(n);
        let (cpu0, t) = (cpu_seconds(), Instant::now());
        aba_derivatives(&model, &mut ws, &q, &DVector::zeros(n), &tau, Damping::Viscous)
            .expect("derivatives");
        let (first_wall, first_cpu) = (t.elapsed().as_secs_f64(), cpu_seconds() - cpu0);
        let zero = DVector::zeros(n);
        let (best, cpu) = time(3, || {
            aba_derivatives(&model, &mut ws, &q, &zero, &tau, Damping::Viscous).expect("derivatives");
        });
        let lin = time(3, || {
            std::hint::black_box(
                linearize(&model, &mut ws, &q, &LinearizeOptions::default()).expect("linearizes"),
            );
        });
        println!(
            "{{\"links\": {links}, \"dense_first_wall_s\": {first_wall}, \"dense_first_cpu_s\": {first_cpu}, \
             \"dense_best_s\": {best}, \"dense_cpu_per_run_s\": {cpu}, \"linearize_best_s\": {}, \"linearize_cpu_per_run_s\": {}}}",
            lin.0, lin.1
        );
        return;
    }
    let json = args.iter().any(|a| a == "--json");
    let counts: Vec<&String> = args.iter().filter(|a| *a != "--json").collect();
    let sizes: Vec<usize> = if counts.is_empty() {
        vec![10, 30, 100, 300, 1000]
    } else {
        counts.iter().map(|s| s.parse().expect("link counts")).collect()
    };
    let mut rows: Vec<(usize, [f64; 3])> = Vec::new();
    if !json {
        println!(
            "links  states   load: best, CPU/run   linearize: best, CPU/run   whole call: best, CPU/run  (ms)"
        );
    }
    for &links in &sizes {
        let urdf = chain_urdf(links);
        let model = load_urdf(&urdf, &ModelOptions::default()).expect("the chain loads");
        let mut ws = Workspace::new(&model);
        let q = q0(model.dof());
        let opts = LinearizeOptions::default();
        let load = time(3, || {
            std::hint::black_box(load_urdf(&urdf, &ModelOptions::default()).expect("loads"));
        });
        let lin = time(3, || {
            std::hint::black_box(linearize(&model, &mut ws, &q, &opts).expect("linearizes"));
        });
        let whole = time(3, || {
            std::hint::black_box(whole_call(&urdf));
        });
        if json {
            println!(
                "{{\"links\": {links}, \"states\": {}, \"load_s\": {}, \"load_cpu_s\": {}, \"linearize_s\": {}, \
                 \"linearize_cpu_s\": {}, \"whole_s\": {}, \"whole_cpu_s\": {}}}",
                2 * links,
                load.0,
                load.1,
                lin.0,
                lin.1,
                whole.0,
                whole.1
            );
            continue;
        }
        println!(
            "{links:5}  {:6}   {:9.3}, {:9.3}   {:9.3}, {:9.3}   {:9.3}, {:9.3}",
            2 * links,
            load.0 * 1e3,
            load.1 * 1e3,
            lin.0 * 1e3,
            lin.1 * 1e3,
            whole.0 * 1e3,
            whole.1 * 1e3
        );
        rows.push((links, [load.1, lin.1, whole.1]));
    }
    if json {
        return;
    }
    for w in rows.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let dn = (b.0 as f64 / a.0 as f64).ln();
        let slope = |i: usize| (b.1[i] / a.1[i]).ln() / dn;
        println!(
            "CPU-time slope {:4} -> {:4}: load {:.2}, linearize {:.2}, whole call {:.2}",
            a.0,
            b.0,
            slope(0),
            slope(1),
            slope(2)
        );
    }
}
