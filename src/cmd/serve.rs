//! `goalbabble serve-sim`: the project's own robot server. It simulates any body (a preset's,
//! `baxter-left`, `urdf:PATH#LINK`, any of them perturbed) behind the robot line protocol, on TCP or on stdin/stdout,
//! with optional latency, random refusals and dropped connections.

use std::io::{BufReader, Write};
use std::net::TcpListener;
use std::time::Duration;

use anyhow::{bail, Context, Result};
use clap::Args;

use goalbabble::body::{Body, SimBody};
use goalbabble::rng::{stream, Stream};
use goalbabble_lab::config;
use goalbabble_remote::{serve, Hello, ServeEnd, ServeOptions};

/// Flags of `goalbabble serve-sim`.
#[derive(Args)]
pub struct ServeArgs {
    /// The body to simulate: a preset's name (its body and observation noise), baxter-left, or
    /// urdf:PATH#END_LINK; `SPEC?KEY=VALUE&…` simulates it perturbed, a robot that differs from
    /// its model (keys: seed, origin, tilt, length, marker, zero, sag, outliers,
    /// outlier_distance, dropped; docs/protocol.md).
    #[arg(long)]
    pub robot: String,
    /// Address to listen on; port 0 picks a free port. The address is printed on the first line.
    #[arg(long, default_value = "127.0.0.1:7878")]
    pub listen: String,
    /// Serve one session on stdin/stdout instead (for `run --robot 'exec:goalbabble serve-sim ... --stdio'`).
    #[arg(long)]
    pub stdio: bool,
    /// Latency added to every command (ms).
    #[arg(long, default_value_t = 0)]
    pub delay_ms: u64,
    /// Probability that a command is refused.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub refuse_rate: f64,
    /// Close a connection, unanswered, at the command after this many on it.
    #[arg(long)]
    pub drop_after: Option<u64>,
    /// Observation noise σ per coordinate (m); default: the body's (the preset's, 0 otherwise).
    #[arg(long, allow_negative_numbers = true)]
    pub noise: Option<f64>,
    /// Seed of the observation noise (the stream a run with this seed uses in-process) and of
    /// the refusals.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Exit after the first session (however it ends) instead of waiting for the next connection.
    #[arg(long)]
    pub once: bool,
}

/// `goalbabble serve-sim`.
pub fn serve_sim(args: ServeArgs) -> Result<()> {
    if !(0.0..=1.0).contains(&args.refuse_rate) {
        bail!(
            "--refuse-rate should be in [0, 1], but is {}",
            goalbabble::echo::number(args.refuse_rate)
        );
    }
    if let Some(n) = args.noise.filter(|n| !(n.is_finite() && *n >= 0.0)) {
        bail!("--noise should be a standard deviation in metres >= 0, but is {n}");
    }
    let spec = config::body_spec(&args.robot)?;
    let sigma = args.noise.unwrap_or(spec.noise_sigma);
    let mut body = SimBody::new(spec.model.clone(), sigma, stream(args.seed, 0, Stream::Body))?;
    if let Some(faults) = spec.faults {
        body = body.with_faults(faults)?;
    }
    let joints = (1..=body.m()).map(|j| format!("q{j}")).collect();
    let hello = Hello::new(&args.robot, joints, body.limits(), body.n());
    let mut opts = ServeOptions {
        delay: Duration::from_millis(args.delay_ms),
        refuse_rate: args.refuse_rate,
        drop_after: args.drop_after,
        // Refusals draw from their own stream, so that they never shift the noise.
        rng: stream(args.seed, 1, Stream::Body),
    };
    if args.stdio {
        let stdin = std::io::stdin();
        let mut reader = stdin.lock();
        let mut writer = std::io::stdout().lock();
        serve(&mut body, &hello, &mut reader, &mut writer, &mut opts)?;
        return Ok(());
    }
    let listener = TcpListener::bind(&args.listen).with_context(|| format!("cannot listen on {}", args.listen))?;
    let addr = listener.local_addr()?;
    println!("listening on {addr}");
    std::io::stdout().flush()?;
    for conn in listener.incoming() {
        let stream = match conn {
            Ok(s) => s,
            Err(e) => {
                eprintln!("serve-sim: accept failed: {e}");
                continue;
            }
        };
        let peer = stream.peer_addr().map(|a| a.to_string()).unwrap_or_default();
        let _ = stream.set_nodelay(true);
        let mut writer = stream.try_clone()?;
        let mut reader = BufReader::new(stream.try_clone()?);
        let end = serve(&mut body, &hello, &mut reader, &mut writer, &mut opts);
        let _ = stream.shutdown(std::net::Shutdown::Both);
        match end {
            Ok(ServeEnd::Dropped) => eprintln!("serve-sim: dropped the connection from {peer} (--drop-after)"),
            Ok(end) => eprintln!("serve-sim: session with {peer} ended ({end:?})"),
            Err(e) => eprintln!("serve-sim: session with {peer} failed: {e}"),
        }
        if args.once {
            break;
        }
    }
    Ok(())
}
