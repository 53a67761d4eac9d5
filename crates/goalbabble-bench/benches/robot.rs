//! Benchmarks of the real-robot path: one command's round trip through `RemoteBody` to a served
//! simulated body over loopback TCP, parsing a protocol line, and writing a run's checkpoint
//! (state → JSON) after a full 10R run.
//!
//! `cargo bench -p goalbabble-bench --bench robot`; figures are recorded in docs/speed.md.

use std::hint::black_box;
use std::io::BufReader;
use std::net::TcpListener;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use goalbabble::body::{Body, SimBody};
use goalbabble::rng::{stream, Stream};
use goalbabble_lab::run::{sim_body, Advance, Run};
use goalbabble_lab::{config, Prepared};
use goalbabble_remote::protocol::parse_robot_line;
use goalbabble_remote::{serve, Endpoint, Hello, RemoteBody, RemoteOptions, ServeOptions};

fn prepared(preset: &str) -> Prepared {
    Prepared::new(config::load(None, Some(preset), &[]).expect("preset")).expect("targets")
}

fn benches(c: &mut Criterion) {
    // A served Baxter on a loopback port, in a thread.
    let p = prepared("baxter-paper");
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
    let addr = listener.local_addr().expect("addr").to_string();
    let model = p.config.body.model.clone();
    std::thread::spawn(move || {
        let mut body = SimBody::new(model, 0.0025, stream(1, 0, Stream::Body)).expect("body");
        let joints = (1..=7).map(|j| format!("q{j}")).collect();
        let hello = Hello::new("bench", joints, body.limits(), 3);
        let mut opts = ServeOptions {
            delay: Duration::ZERO,
            refuse_rate: 0.0,
            drop_after: None,
            rng: stream(1, 1, Stream::Body),
        };
        for conn in listener.incoming() {
            let Ok(s) = conn else { return };
            let _ = s.set_nodelay(true);
            let (Ok(mut w), Ok(r)) = (s.try_clone(), s.try_clone()) else {
                return;
            };
            let _ = serve(&mut body, &hello, &mut BufReader::new(r), &mut w, &mut opts);
        }
    });
    let mut robot =
        RemoteBody::connect(Endpoint::Tcp(addr), RemoteOptions::default(), Box::new(|_| {})).expect("connect");
    let q = [-0.17, -0.25, -0.12, 0.93, -0.71, 1.72, 0.61];
    let mut x = [0.0; 3];
    c.bench_function("remote execute round trip, loopback TCP, baxter", |b| {
        b.iter(|| robot.execute(black_box(&q), &mut x).expect("execute"))
    });
    let line = r#"{"type":"observed","id":123456,"x":[0.6471234567891234,0.3012345678912345,0.1098765432109876]}"#;
    c.bench_function("parse an observed line", |b| {
        b.iter(|| parse_robot_line(black_box(line)))
    });
    // The checkpoint of a finished planar10 run (140 prototypes).
    let p10 = prepared("planar10");
    let mut body = sim_body(&p10, 1, 0).expect("body");
    let mut s = Run::new(&p10, 1, 0, body.limits()).expect("run");
    while let Advance::Epoch(_) = s.next_epoch(&mut body, &|| false) {}
    let bytes = serde_json::to_string(&s.state()).expect("json").len();
    eprintln!("planar10 checkpoint after 500 epochs: {bytes} bytes of JSON");
    c.bench_function("checkpoint to JSON, planar10 after 500 epochs", |b| {
        b.iter(|| serde_json::to_string(&s.state()).expect("json"))
    });
}

criterion_group!(robot, benches);
criterion_main!(robot);
