//! Times the linearization of serial chains of 10…1000 revolute links (issue #16): the
//! linearization of a loaded model, and the whole call with the URDF parsed from text
//! (parse, model, workspace, linearization), each the best of a number of runs, then the
//! log-log slope between consecutive sizes. The chain is the one of `tools/bench_python.py`
//! (axes alternating z and y, 0.1 m apart, 1 kg links, damping 0.1), at `q_i = 0.3 sin i`.
//!
//! Run: `cargo run --release -p luenberger-robot --example time_linearize_chain -- [LINKS...]`
//! (default 10 30 100 300 1000). With `--once LINKS` it makes one whole call and exits, for a
//! peak-memory measurement (`/usr/bin/time -v`).

use luenberger_robot::{linearize, load_urdf, LinearizeOptions, ModelOptions, Workspace};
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
    let sizes: Vec<usize> = if args.is_empty() {
        vec![10, 30, 100, 300, 1000]
    } else {
        args.iter().map(|s| s.parse().expect("link counts")).collect()
    };
    let mut rows: Vec<(usize, f64, f64)> = Vec::new();
    for &links in &sizes {
        let urdf = chain_urdf(links);
        let model = load_urdf(&urdf, &ModelOptions::default()).expect("the chain loads");
        let mut ws = Workspace::new(&model);
        let q = q0(model.dof());
        let opts = LinearizeOptions::default();
        // Enough repetitions for about 0.3 s per size, at least 3.
        let probe = Instant::now();
        std::hint::black_box(linearize(&model, &mut ws, &q, &opts).expect("linearizes"));
        let once = probe.elapsed().as_secs_f64();
        let reps = ((0.3 / once) as usize).clamp(3, 2000);
        let mut best_lin = f64::INFINITY;
        for _ in 0..reps {
            let t = Instant::now();
            std::hint::black_box(linearize(&model, &mut ws, &q, &opts).expect("linearizes"));
            best_lin = best_lin.min(t.elapsed().as_secs_f64());
        }
        let mut best_whole = f64::INFINITY;
        for _ in 0..reps {
            let t = Instant::now();
            std::hint::black_box(whole_call(&urdf));
            best_whole = best_whole.min(t.elapsed().as_secs_f64());
        }
        println!(
            "links {links:5}  states {:5}  linearize {:10.3} ms  whole call {:10.3} ms  (best of {reps})",
            2 * links,
            best_lin * 1e3,
            best_whole * 1e3
        );
        rows.push((links, best_lin, best_whole));
    }
    for w in rows.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let dn = (b.0 as f64 / a.0 as f64).ln();
        println!(
            "slope {:4} -> {:4}: linearize {:.2}, whole call {:.2}",
            a.0,
            b.0,
            (b.1 / a.1).ln() / dn,
            (b.2 / a.2).ln() / dn
        );
    }
}
