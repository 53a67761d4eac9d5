//! The robot side of the line protocol: serves any [`Body`] on a connection, with optional
//! latency, random refusals and dropped connections (`goalbabble serve-sim`), so that the remote
//! path is exercised for real.

use std::io::{BufRead, Write};
use std::time::Duration;

use rand::Rng as _;

use super::protocol::{parse_command_line, read_line, to_line, Command, Hello, RobotMessage};
use goalbabble::body::{Body, BodyError};
use goalbabble::rng::Rng;

/// Faults and latency a served body shows.
#[derive(Debug, Clone)]
pub struct ServeOptions {
    /// Latency added to every command.
    pub delay: Duration,
    /// Probability that a command is refused (without moving).
    pub refuse_rate: f64,
    /// Close the connection, unanswered, at the command after this many on one connection.
    pub drop_after: Option<u64>,
    /// Draws of the refusals.
    pub rng: Rng,
}

/// How a served session ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ServeEnd {
    /// The client said bye.
    Bye,
    /// The client closed the connection.
    Closed,
    /// The server dropped it (`drop_after`).
    Dropped,
}

/// Serves `body` on one connection: sends `hello`, then answers commands until the client says
/// bye, closes, or `drop_after` strikes. Malformed commands are answered with a failure (id 0)
/// and the session goes on.
pub fn serve(
    body: &mut dyn Body,
    hello: &Hello,
    reader: &mut dyn BufRead,
    writer: &mut dyn Write,
    opts: &mut ServeOptions,
) -> std::io::Result<ServeEnd> {
    writer.write_all(to_line(&RobotMessage::Hello(hello.clone())).as_bytes())?;
    writer.flush()?;
    let mut buf = Vec::new();
    let mut x = vec![0.0; body.n()];
    let mut served = 0u64;
    loop {
        let line = match read_line(reader, &mut buf) {
            Ok(Some(l)) => l,
            Ok(None) => return Ok(ServeEnd::Closed),
            Err(e) if e.kind() == std::io::ErrorKind::InvalidData => {
                let reply = RobotMessage::Failed {
                    id: 0,
                    reason: e.to_string(),
                };
                writer.write_all(to_line(&reply).as_bytes())?;
                writer.flush()?;
                continue;
            }
            Err(e) => return Err(e),
        };
        if line.trim().is_empty() {
            continue;
        }
        let reply = match parse_command_line(&line) {
            Err(e) => RobotMessage::Failed {
                id: 0,
                reason: e.to_string(),
            },
            Ok(Command::Bye) => return Ok(ServeEnd::Bye),
            Ok(Command::Execute { id, q }) => {
                if opts.drop_after.is_some_and(|k| served >= k) {
                    return Ok(ServeEnd::Dropped);
                }
                served += 1;
                if !opts.delay.is_zero() {
                    std::thread::sleep(opts.delay);
                }
                if opts.refuse_rate > 0.0 && opts.rng.random::<f64>() < opts.refuse_rate {
                    RobotMessage::Refused {
                        id,
                        reason: "simulated refusal".into(),
                    }
                } else {
                    match body.execute(&q, &mut x) {
                        Ok(()) => RobotMessage::Observed { id, x: x.clone() },
                        Err(BodyError::Refused(reason)) => RobotMessage::Refused { id, reason },
                        Err(e) => RobotMessage::Failed {
                            id,
                            reason: e.to_string(),
                        },
                    }
                }
            }
        };
        writer.write_all(to_line(&reply).as_bytes())?;
        writer.flush()?;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::parse_robot_line;
    use goalbabble::body::{JointLimits, Kinematics, PlanarArm, SimBody};
    use goalbabble::rng::{stream, Stream};
    use std::sync::Arc;

    fn body() -> SimBody {
        let arm: Arc<dyn Kinematics> = Arc::new(
            PlanarArm::new(
                vec![0.5, 0.5],
                0.0,
                JointLimits::new(vec![-1.0; 2], vec![1.0; 2]).unwrap(),
            )
            .unwrap(),
        );
        SimBody::new(arm, 0.0, stream(0, 0, Stream::Body)).unwrap()
    }

    fn session(input: &str, drop_after: Option<u64>) -> (ServeEnd, Vec<RobotMessage>) {
        let mut b = body();
        let hello = Hello::new("2r", vec!["a".into(), "b".into()], b.limits(), 2);
        let mut out = Vec::new();
        let mut opts = ServeOptions {
            delay: Duration::ZERO,
            refuse_rate: 0.0,
            drop_after,
            rng: stream(0, 0, Stream::Body),
        };
        let end = serve(&mut b, &hello, &mut input.as_bytes(), &mut out, &mut opts).unwrap();
        let text = String::from_utf8(out).unwrap();
        (end, text.lines().map(|l| parse_robot_line(l).unwrap()).collect())
    }

    #[test]
    fn answers_commands_and_survives_garbage() {
        let input = "{\"type\":\"execute\",\"id\":1,\"q\":[0,0]}\nnonsense\n{\"type\":\"execute\",\"id\":2,\"q\":[0]}\n{\"type\":\"bye\"}\n";
        let (end, msgs) = session(input, None);
        assert_eq!(end, ServeEnd::Bye);
        assert!(matches!(msgs[0], RobotMessage::Hello(_)));
        match &msgs[1] {
            RobotMessage::Observed { id: 1, x } => assert!((x[0] - 1.0).abs() < 1e-12),
            other => panic!("{other:?}"),
        }
        assert!(matches!(&msgs[2], RobotMessage::Failed { id: 0, reason } if reason.contains("malformed")));
        assert!(matches!(&msgs[3], RobotMessage::Failed { id: 2, reason } if reason.contains("2 joints")));
    }

    #[test]
    fn drops_the_connection_when_told() {
        let cmd = "{\"type\":\"execute\",\"id\":1,\"q\":[0,0]}\n".repeat(3);
        let (end, msgs) = session(&cmd, Some(2));
        assert_eq!(end, ServeEnd::Dropped);
        assert_eq!(msgs.len(), 3, "hello and two answers");
    }
}
