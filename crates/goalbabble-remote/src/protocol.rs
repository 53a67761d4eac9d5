//! The robot line protocol, version 1: one JSON object per line (UTF-8, `\n`-terminated), over
//! TCP or a child process's stdin/stdout. The robot speaks first:
//!
//! ```text
//! robot → goalbabble  {"type":"hello","protocol":"goalbabble-robot","version":1,"name":"baxter",
//!                      "joints":["s0",...],"q_min":[...],"q_max":[...],"n":3}
//! goalbabble → robot  {"type":"execute","id":1,"q":[...]}
//! robot → goalbabble  {"type":"observed","id":1,"x":[...]}
//!                   | {"type":"refused","id":1,"reason":"self-collision"}
//!                   | {"type":"failed","id":1,"reason":"controller error"}
//! goalbabble → robot  {"type":"bye"}
//! ```
//!
//! Every reply carries the id of its command; replies to older ids (after a retry) are ignored.
//! Parsing never panics: lines longer than [`MAX_LINE`] bytes, malformed JSON, unknown types,
//! wrong dimensions and non-finite numbers are errors that say what was wrong.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use goalbabble::body::JointLimits;

/// The protocol's name, sent in the hello.
pub const PROTOCOL: &str = "goalbabble-robot";
/// The protocol version this build speaks.
pub const VERSION: u32 = 1;
/// Longest accepted line (bytes), against runaway peers.
pub const MAX_LINE: usize = 1 << 20;

/// Errors of protocol lines.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ProtocolError {
    /// Not a protocol message.
    #[error("malformed protocol line ({reason}): {line}")]
    Malformed {
        /// What the parser said.
        reason: String,
        /// The line, shortened.
        line: String,
    },
    /// A message that is well-formed but wrong (dimensions, values, version).
    #[error("{0}")]
    Invalid(String),
}

/// A message from the robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RobotMessage {
    /// The robot's self-description, its first line.
    Hello(Hello),
    /// The command `id` was executed; `x` is the observed end-effector position.
    Observed {
        /// The command's id.
        id: u64,
        /// Observed position (n values).
        x: Vec<f64>,
    },
    /// The robot declined command `id` (safety, planning); it did not move.
    Refused {
        /// The command's id.
        id: u64,
        /// Why.
        reason: String,
    },
    /// Command `id` failed on the robot.
    Failed {
        /// The command's id.
        id: u64,
        /// Why.
        reason: String,
    },
}

/// The hello: the robot's dimensions, joint names and limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hello {
    /// Always [`PROTOCOL`].
    pub protocol: String,
    /// The protocol version the robot speaks.
    pub version: u32,
    /// The robot's name.
    pub name: String,
    /// Joint names, one per joint (`m` of them).
    pub joints: Vec<String>,
    /// Lower joint limits (rad or m).
    pub q_min: Vec<f64>,
    /// Upper joint limits.
    pub q_max: Vec<f64>,
    /// Task dimensions of the observed positions.
    pub n: usize,
}

impl Hello {
    /// The hello of a robot with these limits.
    pub fn new(name: &str, joints: Vec<String>, limits: &JointLimits, n: usize) -> Self {
        Self {
            protocol: PROTOCOL.into(),
            version: VERSION,
            name: name.into(),
            joints,
            q_min: limits.min().to_vec(),
            q_max: limits.max().to_vec(),
            n,
        }
    }

    /// Checks protocol, version and dimensions, and returns the joint limits.
    pub fn check(&self) -> Result<JointLimits, ProtocolError> {
        if self.protocol != PROTOCOL {
            return Err(ProtocolError::Invalid(format!(
                "the peer speaks protocol {:?}, expected {PROTOCOL:?}",
                self.protocol
            )));
        }
        if self.version != VERSION {
            return Err(ProtocolError::Invalid(format!(
                "the robot speaks protocol version {}, this build speaks version {VERSION}",
                self.version
            )));
        }
        if self.joints.len() != self.q_min.len() || self.joints.len() != self.q_max.len() {
            return Err(ProtocolError::Invalid(format!(
                "the hello names {} joints but gives {} lower and {} upper limits",
                self.joints.len(),
                self.q_min.len(),
                self.q_max.len()
            )));
        }
        if self.n == 0 || self.n > 1000 || self.joints.len() > 10_000 {
            return Err(ProtocolError::Invalid(format!(
                "the hello gives n = {} task dimensions and {} joints; expected 1..=1000 and 1..=10000",
                self.n,
                self.joints.len()
            )));
        }
        JointLimits::new(self.q_min.clone(), self.q_max.clone())
            .map_err(|e| ProtocolError::Invalid(format!("the hello's joint limits: {e}")))
    }
}

/// A message from goalbabble to the robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Command {
    /// Move to `q` and report the observed position.
    Execute {
        /// A number the reply repeats (increasing).
        id: u64,
        /// Joint values (m of them, within the limits).
        q: Vec<f64>,
    },
    /// The session ends; the robot may close the connection.
    Bye,
}

fn shorten(line: &str) -> String {
    goalbabble::echo::echo(line)
}

fn parse<T: for<'de> Deserialize<'de>>(line: &str) -> Result<T, ProtocolError> {
    if line.len() > MAX_LINE {
        return Err(ProtocolError::Malformed {
            reason: format!("longer than {MAX_LINE} bytes"),
            line: shorten(line),
        });
    }
    serde_json::from_str(line.trim_end()).map_err(|e| ProtocolError::Malformed {
        reason: e.to_string(),
        line: shorten(line),
    })
}

/// Parses one line from the robot.
pub fn parse_robot_line(line: &str) -> Result<RobotMessage, ProtocolError> {
    parse(line)
}

/// Parses one line from goalbabble (the robot side's parser).
pub fn parse_command_line(line: &str) -> Result<Command, ProtocolError> {
    parse(line)
}

/// Checks an observed position: `n` finite values.
pub fn check_observed(x: &[f64], n: usize) -> Result<(), ProtocolError> {
    if x.len() != n {
        return Err(ProtocolError::Invalid(format!(
            "the robot reported {} coordinates, expected {n}",
            x.len()
        )));
    }
    if let Some(v) = x.iter().find(|v| !v.is_finite()) {
        return Err(ProtocolError::Invalid(format!(
            "the robot reported a non-finite coordinate {v}"
        )));
    }
    Ok(())
}

/// One message as a protocol line (with its `\n`).
pub fn to_line<T: Serialize>(msg: &T) -> String {
    // Plain data of strings and finite numbers: serialising cannot fail; a non-finite number
    // would become `null`, which the peer rejects with a message.
    let mut s = serde_json::to_string(msg).unwrap_or_else(|_| "{}".into());
    s.push('\n');
    s
}

/// Reads one line of at most [`MAX_LINE`] bytes; `Ok(None)` at the end of the stream. A longer
/// line is consumed up to its end and reported as an error.
pub fn read_line(r: &mut dyn std::io::BufRead, buf: &mut Vec<u8>) -> std::io::Result<Option<String>> {
    buf.clear();
    let mut too_long = false;
    loop {
        let chunk = r.fill_buf()?;
        if chunk.is_empty() {
            if buf.is_empty() && !too_long {
                return Ok(None);
            }
            break;
        }
        let (take, done) = match chunk.iter().position(|&b| b == b'\n') {
            Some(i) => (i + 1, true),
            None => (chunk.len(), false),
        };
        if buf.len() + take <= MAX_LINE + 1 {
            buf.extend_from_slice(&chunk[..take]);
        } else {
            too_long = true;
        }
        r.consume(take);
        if done {
            break;
        }
    }
    if too_long {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("a line longer than {MAX_LINE} bytes"),
        ));
    }
    match String::from_utf8(std::mem::take(buf)) {
        Ok(s) => Ok(Some(s)),
        Err(_) => Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "a line that is not UTF-8",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_round_trip() {
        let limits = JointLimits::new(vec![-1.0, -2.0], vec![1.0, 2.0]).unwrap();
        let hello = RobotMessage::Hello(Hello::new("arm", vec!["a".into(), "b".into()], &limits, 2));
        let line = to_line(&hello);
        assert!(line.starts_with("{\"type\":\"hello\""), "{line}");
        assert_eq!(parse_robot_line(&line).unwrap(), hello);
        let cmd = Command::Execute {
            id: 7,
            q: vec![0.1, -0.2],
        };
        assert_eq!(parse_command_line(&to_line(&cmd)).unwrap(), cmd);
        assert_eq!(parse_command_line("{\"type\":\"bye\"}").unwrap(), Command::Bye);
        let obs = parse_robot_line("{\"type\":\"observed\",\"id\":3,\"x\":[0.5,1e-3]}").unwrap();
        assert_eq!(
            obs,
            RobotMessage::Observed {
                id: 3,
                x: vec![0.5, 1e-3]
            }
        );
    }

    #[test]
    fn bad_lines_say_what_is_wrong() {
        let e = parse_robot_line("{\"type\":\"observed\",\"id\":3,\"x\":[NaN]}").unwrap_err();
        assert!(e.to_string().contains("malformed"), "{e}");
        let e = parse_robot_line("{\"type\":\"teleport\"}").unwrap_err();
        assert!(e.to_string().contains("teleport"), "{e}");
        assert!(check_observed(&[1.0], 2)
            .unwrap_err()
            .to_string()
            .contains("expected 2"));
        let mut h = Hello::new(
            "a",
            vec!["j".into()],
            &JointLimits::new(vec![0.0], vec![1.0]).unwrap(),
            2,
        );
        h.version = 9;
        assert!(h.check().unwrap_err().to_string().contains("version 9"));
        h.version = VERSION;
        h.q_min = vec![2.0];
        assert!(h.check().unwrap_err().to_string().contains("limits"));
        let long = "x".repeat(MAX_LINE + 10);
        assert!(parse_robot_line(&long).unwrap_err().to_string().contains("longer"));
    }

    #[test]
    fn read_line_caps_the_length() {
        let data = format!("{}\nok\n", "y".repeat(MAX_LINE + 5));
        let mut r = std::io::BufReader::new(data.as_bytes());
        let mut buf = Vec::new();
        assert!(read_line(&mut r, &mut buf).is_err());
        assert_eq!(read_line(&mut r, &mut buf).unwrap().as_deref(), Some("ok\n"));
        assert_eq!(read_line(&mut r, &mut buf).unwrap(), None);
    }
}
