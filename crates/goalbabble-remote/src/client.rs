//! [`RemoteBody`]: a [`Body`] driven over the robot line protocol ([`super::protocol`]), by TCP
//! or through a child process's stdin/stdout. Refusals and failures of single commands come back
//! as skippable errors; a command without reply in time is sent again a bounded number of times;
//! a dropped connection is re-established (the robot must say the same hello); only when that
//! fails does the body report [`BodyError::Lost`].

use std::io::{BufReader, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::process::{Child, Command as Process, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use thiserror::Error;

use super::protocol::{check_observed, parse_robot_line, read_line, to_line, Command, Hello, RobotMessage};
use goalbabble::body::{check_command, Body, BodyError, JointLimits, Kinematics};

/// Where the robot is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Endpoint {
    /// `tcp://HOST:PORT`: a robot server to connect to.
    Tcp(String),
    /// `exec:COMMAND ARGS...`: a program to start that speaks the protocol on stdin/stdout
    /// (arguments split at whitespace, no shell quoting).
    Exec(Vec<String>),
}

/// A `--robot` spec that is neither `tcp://HOST:PORT` nor `exec:COMMAND ARGS`.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum EndpointError {
    /// `tcp://` without a host and a port number.
    #[error("robot address {0:?} should be tcp://HOST:PORT")]
    Tcp(String),
    /// `exec:` without a command.
    #[error("robot command {0:?} is empty; expected exec:COMMAND ARGS")]
    EmptyCommand(String),
    /// Something else.
    #[error(
        "robot {0:?} should be tcp://HOST:PORT or exec:COMMAND ARGS (a robot speaking the goalbabble-robot protocol)"
    )]
    Unknown(String),
}

/// Why a connection to the robot could not be opened or re-opened.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
enum ConnectError {
    #[error("cannot resolve {addr}: {reason}")]
    Resolve { addr: String, reason: String },
    #[error("{0}")]
    Connect(String),
    #[error("cannot start {command:?}: {reason}")]
    Spawn { command: String, reason: String },
    #[error("the robot process has no stdin/stdout")]
    NoPipes,
    #[error("{0}")]
    Hello(String),
    #[error("the robot came back with m = {m}, n = {n} instead of m = {was_m}, n = {was_n}")]
    Changed {
        m: usize,
        n: usize,
        was_m: usize,
        was_n: usize,
    },
}

impl Endpoint {
    /// Parses `tcp://HOST:PORT` or `exec:COMMAND ARGS...`.
    pub fn parse(spec: &str) -> Result<Self, EndpointError> {
        if let Some(addr) = spec.strip_prefix("tcp://") {
            let ok = addr
                .rsplit_once(':')
                .is_some_and(|(host, port)| !host.is_empty() && port.parse::<u16>().is_ok());
            if !ok {
                return Err(EndpointError::Tcp(spec.into()));
            }
            return Ok(Endpoint::Tcp(addr.to_string()));
        }
        if let Some(cmd) = spec.strip_prefix("exec:") {
            let argv: Vec<String> = cmd.split_whitespace().map(str::to_string).collect();
            if argv.is_empty() {
                return Err(EndpointError::EmptyCommand(spec.into()));
            }
            return Ok(Endpoint::Exec(argv));
        }
        Err(EndpointError::Unknown(spec.into()))
    }
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Endpoint::Tcp(a) => write!(f, "tcp://{a}"),
            Endpoint::Exec(argv) => write!(f, "exec:{}", argv.join(" ")),
        }
    }
}

/// Timeouts and bounds of a [`RemoteBody`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RemoteOptions {
    /// How long to wait for the reply to a command (and for the hello).
    pub timeout: Duration,
    /// How often a command without reply is sent again before it counts as failed.
    pub retries: usize,
    /// Attempts to re-establish a lost connection, per command, before the robot counts as lost.
    pub reconnects: usize,
    /// Wait before a reconnection attempt (grows linearly with the attempt).
    pub reconnect_delay: Duration,
    /// Observation noise to assume for "as observed" evaluation (the robot's repeatability).
    pub observation_noise: f64,
}

impl Default for RemoteOptions {
    fn default() -> Self {
        Self {
            timeout: Duration::from_secs(30),
            retries: 2,
            reconnects: 5,
            reconnect_delay: Duration::from_millis(200),
            observation_noise: 0.0,
        }
    }
}

/// What happened on the wire so far.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RemoteStats {
    /// Commands sent (retries included).
    pub sent: u64,
    /// Positions received.
    pub observed: u64,
    /// Refusals received.
    pub refused: u64,
    /// Failures received or unusable replies.
    pub failed: u64,
    /// Replies not received in time.
    pub timeouts: u64,
    /// Connections re-established.
    pub reconnects: u64,
}

struct Connection {
    lines: Receiver<std::io::Result<String>>,
    writer: Box<dyn Write + Send>,
    tcp: Option<TcpStream>,
    child: Option<Child>,
}

impl Drop for Connection {
    fn drop(&mut self) {
        if let Some(s) = &self.tcp {
            let _ = s.shutdown(std::net::Shutdown::Both);
        }
        if let Some(c) = self.child.as_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn spawn_reader(r: impl std::io::Read + Send + 'static) -> Receiver<std::io::Result<String>> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut r = BufReader::new(r);
        let mut buf = Vec::new();
        loop {
            match read_line(&mut r, &mut buf) {
                Ok(Some(line)) => {
                    if tx.send(Ok(line)).is_err() {
                        return;
                    }
                }
                Ok(None) => {
                    let _ = tx.send(Err(std::io::Error::new(
                        std::io::ErrorKind::UnexpectedEof,
                        "the robot closed the connection",
                    )));
                    return;
                }
                Err(e) if e.kind() == std::io::ErrorKind::InvalidData => {
                    if tx.send(Err(e)).is_err() {
                        return;
                    }
                }
                Err(e) => {
                    let _ = tx.send(Err(e));
                    return;
                }
            }
        }
    });
    rx
}

fn open(endpoint: &Endpoint, timeout: Duration) -> Result<(Connection, Hello), ConnectError> {
    let mut conn = match endpoint {
        Endpoint::Tcp(addr) => {
            let addrs: Vec<_> = addr
                .to_socket_addrs()
                .map_err(|e| ConnectError::Resolve {
                    addr: addr.clone(),
                    reason: e.to_string(),
                })?
                .collect();
            let mut last = format!("{addr} resolves to no address");
            let mut stream = None;
            for a in addrs {
                match TcpStream::connect_timeout(&a, timeout) {
                    Ok(s) => {
                        stream = Some(s);
                        break;
                    }
                    Err(e) => last = format!("cannot connect to {a}: {e}"),
                }
            }
            let stream = stream.ok_or(ConnectError::Connect(last))?;
            let _ = stream.set_nodelay(true);
            let reader = stream.try_clone().map_err(|e| ConnectError::Connect(e.to_string()))?;
            let writer = stream.try_clone().map_err(|e| ConnectError::Connect(e.to_string()))?;
            Connection {
                lines: spawn_reader(reader),
                writer: Box::new(writer),
                tcp: Some(stream),
                child: None,
            }
        }
        Endpoint::Exec(argv) => {
            let mut child = Process::new(&argv[0])
                .args(&argv[1..])
                .stdin(Stdio::piped())
                .stdout(Stdio::piped())
                .stderr(Stdio::inherit())
                .spawn()
                .map_err(|e| ConnectError::Spawn {
                    command: argv.join(" "),
                    reason: e.to_string(),
                })?;
            let (Some(stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
                let _ = child.kill();
                return Err(ConnectError::NoPipes);
            };
            Connection {
                lines: spawn_reader(stdout),
                writer: Box::new(stdin),
                tcp: None,
                child: Some(child),
            }
        }
    };
    let hello = match conn.lines.recv_timeout(timeout) {
        Ok(Ok(line)) => match parse_robot_line(&line) {
            Ok(RobotMessage::Hello(h)) => h,
            Ok(other) => {
                return Err(ConnectError::Hello(format!(
                    "the robot's first line should be a hello, but is {other:?}"
                )))
            }
            Err(e) => return Err(ConnectError::Hello(format!("the robot's hello: {e}"))),
        },
        Ok(Err(e)) => return Err(ConnectError::Hello(format!("no hello from the robot: {e}"))),
        Err(_) => {
            return Err(ConnectError::Hello(format!(
                "no hello from the robot within {timeout:?}"
            )))
        }
    };
    hello.check().map_err(|e| ConnectError::Hello(e.to_string()))?;
    conn.writer.flush().map_err(|e| ConnectError::Connect(e.to_string()))?;
    Ok((conn, hello))
}

enum Reply {
    Observed(Vec<f64>),
    Refused(String),
    Failed(String),
    Unusable(String),
    /// A reply to command `.0`, which was not sent yet: the robot does not follow the protocol.
    Ahead(u64),
    /// A second reply to command `.0`, which was sent once and answered: one of the two answered
    /// it ahead of time (the protocol is broken the same way, found one command later).
    Twice(u64),
    Timeout,
    Lost(String),
}

/// Text from the robot made safe to print: control characters (terminal escapes, newlines)
/// shown escaped, at most 200 characters (`goalbabble::echo`).
pub fn sanitize(text: &str) -> String {
    goalbabble::echo::echo(text)
}

/// Incidents of one kind printed one by one before the rest are only counted.
const SHOWN: u64 = 3;

/// A robot behind the line protocol (see the module docs).
pub struct RemoteBody {
    endpoint: Endpoint,
    opts: RemoteOptions,
    conn: Option<Connection>,
    hello: Hello,
    limits: JointLimits,
    next_id: u64,
    stats: RemoteStats,
    log: Box<dyn FnMut(&str) + Send>,
    q_buf: Vec<f64>,
    /// Reconnections since the robot last answered a command: a robot that greets on every
    /// reconnection but answers nothing has not been reached, and runs out of `reconnects` too.
    unanswered_reconnects: usize,
    /// The last command, when it was sent once and answered on the connection still open: a
    /// second reply to it is the robot's mistake ([`Reply::Twice`]).
    answered_once: Option<u64>,
}

impl RemoteBody {
    /// Connects to the robot and reads its hello. `log` receives one line per incident
    /// (refusal, failure, timeout, reconnection).
    pub fn connect(
        endpoint: Endpoint,
        opts: RemoteOptions,
        log: Box<dyn FnMut(&str) + Send>,
    ) -> Result<Self, BodyError> {
        let (conn, hello) = open(&endpoint, opts.timeout).map_err(|e| match e {
            ConnectError::Hello(_) | ConnectError::Changed { .. } => BodyError::Protocol(format!("{endpoint}: {e}")),
            _ => BodyError::Lost(format!("{endpoint}: {e}")),
        })?;
        let limits = hello.check().map_err(|e| BodyError::Invalid(e.to_string()))?;
        let m = limits.m();
        Ok(Self {
            endpoint,
            opts,
            conn: Some(conn),
            hello,
            limits,
            next_id: 0,
            stats: RemoteStats::default(),
            log,
            q_buf: vec![0.0; m],
            unanswered_reconnects: 0,
            answered_once: None,
        })
    }

    /// The robot's hello.
    pub fn hello(&self) -> &Hello {
        &self.hello
    }

    /// What happened on the wire so far.
    pub fn stats(&self) -> RemoteStats {
        self.stats
    }

    /// Logs an incident of a kind already counted `count` times: the first few in full, then
    /// once that further ones are only counted.
    fn incident(&mut self, count: u64, what: &str, message: String) {
        if count <= SHOWN {
            (self.log)(&message);
        }
        if count == SHOWN {
            (self.log)(&format!(
                "further {what} are counted, not printed (the summary at the end has the totals)"
            ));
        }
    }

    /// A robot that broke the protocol while command `id` ran: counted as a failure, logged, and
    /// the error that stops the run.
    fn broken(&mut self, id: u64, e: String) -> BodyError {
        self.stats.failed += 1;
        (self.log)(&format!("command {id}: {e}"));
        BodyError::Protocol(format!("{}: {e}", self.endpoint))
    }

    fn reconnect(&mut self, attempt: usize) -> Result<(), ConnectError> {
        std::thread::sleep(self.opts.reconnect_delay * attempt as u32);
        let (conn, hello) = open(&self.endpoint, self.opts.timeout)?;
        if hello.joints.len() != self.hello.joints.len() || hello.n != self.hello.n {
            return Err(ConnectError::Changed {
                m: hello.joints.len(),
                n: hello.n,
                was_m: self.hello.joints.len(),
                was_n: self.hello.n,
            });
        }
        self.conn = Some(conn);
        self.stats.reconnects += 1;
        Ok(())
    }

    /// Sends command `id` (`resend`: again, after a timeout) and waits for its reply. A reply
    /// for a command not sent yet — already waiting before this one went out, or for a later id
    /// — is never taken as this command's: it is [`Reply::Ahead`], which stops the run, since
    /// none of that robot's replies can be trusted to answer the command they name.
    fn exchange(&mut self, id: u64, line: &str, resend: bool) -> Reply {
        let once = self.answered_once;
        let Some(conn) = self.conn.as_mut() else {
            return Reply::Lost("not connected".into());
        };
        // What arrived before this command went out: late replies to earlier commands are
        // dropped; a reply to this one counts only if it was sent before (a resend).
        loop {
            match conn.lines.try_recv() {
                Ok(Ok(text)) => match reply_of(&text) {
                    Some((r, reply)) if r == id && resend => return reply,
                    Some((r, _)) if r >= id => return Reply::Ahead(r),
                    Some((r, _)) if Some(r) == once => return Reply::Twice(r),
                    _ => {}
                },
                Ok(Err(e)) if e.kind() == std::io::ErrorKind::InvalidData => return Reply::Unusable(e.to_string()),
                Ok(Err(e)) => return Reply::Lost(e.to_string()),
                Err(_) => break,
            }
        }
        if let Err(e) = conn.writer.write_all(line.as_bytes()).and_then(|_| conn.writer.flush()) {
            return Reply::Lost(format!("sending: {e}"));
        }
        self.stats.sent += 1;
        let deadline = Instant::now() + self.opts.timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match conn.lines.recv_timeout(left) {
                Ok(Ok(text)) => match reply_of(&text) {
                    Some((r, reply)) if r == id => return reply,
                    Some((r, _)) if r > id => return Reply::Ahead(r),
                    Some((r, _)) if Some(r) == once => return Reply::Twice(r),
                    // A late reply to an earlier command, or a stray hello: not ours.
                    Some(_) => continue,
                    None => match parse_robot_line(&text) {
                        Ok(_) => continue,
                        Err(e) => return Reply::Unusable(e.to_string()),
                    },
                },
                Ok(Err(e)) if e.kind() == std::io::ErrorKind::InvalidData => return Reply::Unusable(e.to_string()),
                Ok(Err(e)) => return Reply::Lost(e.to_string()),
                Err(RecvTimeoutError::Timeout) => return Reply::Timeout,
                Err(RecvTimeoutError::Disconnected) => return Reply::Lost("the connection ended".into()),
            }
        }
    }
}

/// A robot line that answers a command: its id and the reply; `None` for anything else.
fn reply_of(text: &str) -> Option<(u64, Reply)> {
    match parse_robot_line(text) {
        Ok(RobotMessage::Observed { id, x }) => Some((id, Reply::Observed(x))),
        Ok(RobotMessage::Refused { id, reason }) => Some((id, Reply::Refused(reason))),
        Ok(RobotMessage::Failed { id, reason }) => Some((id, Reply::Failed(reason))),
        _ => None,
    }
}

/// The message for a second reply to command `r`, sent once.
fn twice(r: u64) -> String {
    format!(
        "the robot answered command {r} twice, though it was sent once: one of the replies came before its command was sent, so no reply of this robot can be trusted to be its command's"
    )
}

/// The message for a reply to command `r` that was not sent yet.
fn ahead(r: u64) -> String {
    format!(
        "the robot answered command {r} before it was sent; a reply must answer a command already sent, so no reply of this robot can be trusted to be its command's"
    )
}

impl Drop for RemoteBody {
    fn drop(&mut self) {
        if let Some(conn) = self.conn.as_mut() {
            let _ = conn.writer.write_all(to_line(&Command::Bye).as_bytes());
            let _ = conn.writer.flush();
        }
    }
}

impl Body for RemoteBody {
    fn m(&self) -> usize {
        self.limits.m()
    }

    fn n(&self) -> usize {
        self.hello.n
    }

    fn limits(&self) -> &JointLimits {
        &self.limits
    }

    fn execute(&mut self, q: &[f64], x: &mut [f64]) -> Result<(), BodyError> {
        check_command(self.m(), q)?;
        if x.len() != self.n() {
            return Err(BodyError::Dimension {
                expected: self.n(),
                got: x.len(),
            });
        }
        self.q_buf.copy_from_slice(q);
        self.limits.clip(&mut self.q_buf);
        self.next_id += 1;
        let id = self.next_id;
        let line = to_line(&Command::Execute {
            id,
            q: self.q_buf.clone(),
        });
        let mut timeouts = 0usize;
        loop {
            if self.conn.is_none() {
                let attempts = self.unanswered_reconnects;
                if attempts >= self.opts.reconnects {
                    return Err(BodyError::Lost(format!(
                        "{}: the connection could not be re-established after {attempts} attempts (a robot that greets on reconnecting but answers no command is not reached either)",
                        self.endpoint
                    )));
                }
                self.unanswered_reconnects += 1;
                match self.reconnect(attempts + 1) {
                    Ok(()) => (self.log)(&format!("command {id}: reconnected to {}", self.endpoint)),
                    Err(e @ ConnectError::Changed { .. }) => {
                        return Err(BodyError::Protocol(format!("{}: {e}", self.endpoint)));
                    }
                    Err(e) => {
                        (self.log)(&format!(
                            "command {id}: reconnection attempt {} failed: {e}",
                            attempts + 1
                        ));
                        continue;
                    }
                }
            }
            let resend = timeouts > 0;
            let reply = self.exchange(id, &line, resend);
            self.answered_once = None;
            if !matches!(reply, Reply::Timeout | Reply::Lost(_)) {
                // The robot answered: it is reached.
                self.unanswered_reconnects = 0;
                if !resend && matches!(reply, Reply::Observed(_) | Reply::Refused(_) | Reply::Failed(_)) {
                    self.answered_once = Some(id);
                }
            }
            match reply {
                Reply::Observed(v) => {
                    if let Err(e) = check_observed(&v, self.n()) {
                        self.stats.failed += 1;
                        let e = sanitize(&e.to_string());
                        self.incident(
                            self.stats.failed,
                            "failures",
                            format!("command {id}: rejected reply: {e}"),
                        );
                        return Err(BodyError::Failed(e));
                    }
                    self.stats.observed += 1;
                    x.copy_from_slice(&v);
                    return Ok(());
                }
                Reply::Refused(reason) => {
                    self.stats.refused += 1;
                    let reason = sanitize(&reason);
                    self.incident(
                        self.stats.refused,
                        "refusals",
                        format!("command {id}: refused: {reason}"),
                    );
                    return Err(BodyError::Refused(reason));
                }
                Reply::Failed(reason) => {
                    self.stats.failed += 1;
                    let reason = sanitize(&reason);
                    self.incident(
                        self.stats.failed,
                        "failures",
                        format!("command {id}: failed on the robot: {reason}"),
                    );
                    return Err(BodyError::Failed(reason));
                }
                Reply::Unusable(e) => {
                    self.stats.failed += 1;
                    let e = sanitize(&e);
                    self.incident(
                        self.stats.failed,
                        "failures",
                        format!("command {id}: rejected reply: {e}"),
                    );
                    return Err(BodyError::Failed(e));
                }
                Reply::Ahead(r) => return Err(self.broken(id, ahead(r))),
                Reply::Twice(r) => return Err(self.broken(id, twice(r))),
                Reply::Timeout => {
                    self.stats.timeouts += 1;
                    timeouts += 1;
                    if timeouts > self.opts.retries {
                        // The link is suspect: start afresh with the next command.
                        self.conn = None;
                        (self.log)(&format!(
                            "command {id}: no reply within {:?}, {} retries; skipped",
                            self.opts.timeout, self.opts.retries
                        ));
                        return Err(BodyError::Failed(format!(
                            "no reply within {:?} after {} retries",
                            self.opts.timeout, self.opts.retries
                        )));
                    }
                    let message = format!("command {id}: no reply within {:?}; sending again", self.opts.timeout);
                    self.incident(self.stats.timeouts, "timeouts", message);
                }
                Reply::Lost(e) => {
                    (self.log)(&format!("command {id}: connection lost ({e}); reconnecting"));
                    self.conn = None;
                }
            }
        }
    }

    fn kinematics(&self) -> Option<&dyn Kinematics> {
        None
    }

    fn observation_noise(&self) -> f64 {
        self.opts.observation_noise
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{BufRead, BufReader};
    use std::net::TcpListener;

    /// A scripted robot: sends a hello for m = 2, n = 2, then answers the k-th command with
    /// `script(k, id)` (None: no answer), possibly after a pause.
    fn robot(script: fn(usize, u64) -> (u64, Option<String>)) -> String {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap().to_string();
        std::thread::spawn(move || {
            let mut k = 0;
            for conn in listener.incoming() {
                let Ok(mut s) = conn else { return };
                let hello = r#"{"type":"hello","protocol":"goalbabble-robot","version":1,"name":"t","joints":["a","b"],"q_min":[-1,-1],"q_max":[1,1],"n":2}"#;
                let _ = writeln!(s, "{hello}");
                let reader = BufReader::new(s.try_clone().unwrap());
                for line in reader.lines() {
                    let Ok(line) = line else { break };
                    let v: serde_json::Value = serde_json::from_str(&line).unwrap();
                    if v["type"] == "bye" {
                        return;
                    }
                    let id = v["id"].as_u64().unwrap();
                    k += 1;
                    let (pause, reply) = script(k, id);
                    std::thread::sleep(Duration::from_millis(pause));
                    match reply {
                        Some(r) => {
                            let _ = writeln!(s, "{r}");
                        }
                        None => break, // drop the connection
                    }
                }
            }
        });
        addr
    }

    fn body(addr: &str) -> RemoteBody {
        let opts = RemoteOptions {
            timeout: Duration::from_millis(150),
            retries: 1,
            reconnects: 2,
            reconnect_delay: Duration::from_millis(10),
            observation_noise: 0.0,
        };
        RemoteBody::connect(Endpoint::Tcp(addr.into()), opts, Box::new(|_| {})).unwrap()
    }

    #[test]
    fn a_reply_to_a_command_not_sent_yet_stops_the_run_and_is_never_taken() {
        // The robot answers each command and at once sends an answer for the next one, which
        // was not sent: that answer must not become the next command's.
        let addr = robot(|k, id| {
            let next = id + 1;
            let x = if k == 1 { 0.25 } else { 0.75 };
            (
                0,
                Some(format!(
                    "{{\"type\":\"observed\",\"id\":{id},\"x\":[{x},0.5]}}\n{{\"type\":\"observed\",\"id\":{next},\"x\":[9,9]}}"
                )),
            )
        });
        let mut b = body(&addr);
        let mut x = [0.0; 2];
        b.execute(&[0.1, 0.1], &mut x).unwrap();
        assert_eq!(x, [0.25, 0.5]);
        // Give the premature line time to arrive before the next command goes out.
        std::thread::sleep(Duration::from_millis(50));
        let e = b.execute(&[0.2, 0.2], &mut x).unwrap_err();
        assert!(matches!(e, BodyError::Protocol(_)), "not a protocol error: {e:?}");
        assert!(!e.is_skippable(), "the run must stop, not skip the command");
        let e = e.to_string();
        assert!(e.contains("answered command 2 before it was sent"), "{e}");
        assert_eq!(x, [0.25, 0.5], "nothing observed for the premature reply");
    }

    #[test]
    fn a_second_reply_to_a_command_sent_once_stops_the_run() {
        // The robot answers every command twice. The first answer is taken; the second, found
        // when the next command goes out (or while it waits), means one of them came early.
        let addr = robot(|_, id| {
            (
                0,
                Some(format!(
                    "{{\"type\":\"observed\",\"id\":{id},\"x\":[0.25,0.5]}}\n{{\"type\":\"observed\",\"id\":{id},\"x\":[9,9]}}"
                )),
            )
        });
        let mut b = body(&addr);
        let mut x = [0.0; 2];
        b.execute(&[0.1, 0.1], &mut x).unwrap();
        assert_eq!(x, [0.25, 0.5]);
        std::thread::sleep(Duration::from_millis(50));
        let e = b.execute(&[0.2, 0.2], &mut x).unwrap_err();
        assert!(matches!(e, BodyError::Protocol(_)) && !e.is_skippable(), "{e:?}");
        assert!(e.to_string().contains("answered command 1 twice"), "{e}");
    }

    #[test]
    fn a_late_reply_is_retried_and_the_stale_one_ignored() {
        // Command 1 is answered after 500 ms, past two 150 ms timeouts: it is sent again each
        // time, and the late answer is taken. The robot then answers the two resends (same id);
        // the next command must skip those stale replies and take its own (the 4th answer).
        let addr = robot(|k, id| {
            let pause = if k == 1 { 500 } else { 0 };
            (pause, Some(format!(r#"{{"type":"observed","id":{id},"x":[{k},0.5]}}"#)))
        });
        let mut b = body(&addr);
        b.opts.retries = 5;
        assert_eq!((b.m(), b.n()), (2, 2));
        let mut x = [0.0; 2];
        b.execute(&[0.1, 0.2], &mut x).unwrap();
        assert_eq!(x[0], 1.0);
        let resent = b.stats().timeouts;
        assert!(resent >= 1, "{:?}", b.stats());
        b.execute(&[0.1, 0.2], &mut x).unwrap();
        assert_eq!(x[0], (resent + 2) as f64, "the stale replies were skipped");
        assert_eq!(b.stats().observed, 2);
    }

    #[test]
    fn a_command_without_reply_fails_after_the_retries() {
        let addr = robot(|_, id| (2000, Some(format!(r#"{{"type":"observed","id":{id},"x":[0,0]}}"#))));
        let mut b = body(&addr);
        let mut x = [0.0; 2];
        let e = b.execute(&[0.0, 0.0], &mut x).unwrap_err();
        assert!(
            matches!(&e, BodyError::Failed(m) if m.contains("after 1 retries")),
            "{e}"
        );
        assert_eq!(b.stats().timeouts, 2);
        assert_eq!(b.stats().sent, 2);
    }

    #[test]
    fn bad_replies_are_rejected_with_a_message() {
        let addr = robot(|k, id| {
            let r = match k {
                1 => format!(r#"{{"type":"observed","id":{id},"x":[NaN,0]}}"#),
                2 => format!(r#"{{"type":"observed","id":{id},"x":[1,2,3]}}"#),
                3 => format!(r#"{{"type":"refused","id":{id},"reason":"collision"}}"#),
                _ => format!(r#"{{"type":"observed","id":{id},"x":[0.25,0.5]}}"#),
            };
            (0, Some(r))
        });
        let mut b = body(&addr);
        let mut x = [0.0; 2];
        let e = b.execute(&[0.0, 0.0], &mut x).unwrap_err();
        assert!(matches!(&e, BodyError::Failed(m) if m.contains("malformed")), "{e}");
        let e = b.execute(&[0.0, 0.0], &mut x).unwrap_err();
        assert!(
            matches!(&e, BodyError::Failed(m) if m.contains("3 coordinates, expected 2")),
            "{e}"
        );
        assert_eq!(
            b.execute(&[0.0, 0.0], &mut x),
            Err(BodyError::Refused("collision".into()))
        );
        b.execute(&[0.0, 0.0], &mut x).unwrap();
        assert_eq!(x, [0.25, 0.5]);
        assert!(matches!(
            b.execute(&[0.0, f64::NAN], &mut x),
            Err(BodyError::NonFinite { joint: 1, .. })
        ));
    }

    #[test]
    fn a_robot_that_greets_but_never_answers_is_lost_after_the_reconnections() {
        // Every connection is greeted and then kept open, silent.
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap().to_string();
        std::thread::spawn(move || {
            let mut open = Vec::new();
            for conn in listener.incoming() {
                let Ok(mut s) = conn else { return };
                let hello = r#"{"type":"hello","protocol":"goalbabble-robot","version":1,"name":"t","joints":["a","b"],"q_min":[-1,-1],"q_max":[1,1],"n":2}"#;
                let _ = writeln!(s, "{hello}");
                open.push(s);
            }
        });
        let mut b = body(&addr);
        let mut x = [0.0; 2];
        // Each command times out and is skipped; the next reconnects (the robot greets again).
        for _ in 0..2 {
            assert!(matches!(b.execute(&[0.0, 0.0], &mut x), Err(BodyError::Failed(_))));
        }
        assert!(matches!(b.execute(&[0.0, 0.0], &mut x), Err(BodyError::Failed(_))));
        let e = b.execute(&[0.0, 0.0], &mut x).unwrap_err();
        assert!(
            matches!(&e, BodyError::Lost(m) if m.contains("could not be re-established after 2 attempts")),
            "{e}"
        );
        assert_eq!(b.stats().reconnects, 2);
    }

    #[test]
    fn a_robot_with_other_dimensions_after_reconnecting_is_a_protocol_error() {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap().to_string();
        std::thread::spawn(move || {
            let mut open = Vec::new();
            for (k, conn) in listener.incoming().enumerate() {
                let Ok(mut s) = conn else { return };
                let (joints, q) = if k == 0 {
                    (r#""a","b""#, "-1,-1")
                } else {
                    (r#""a","b","c""#, "-1,-1,-1")
                };
                let hello = format!(
                    r#"{{"type":"hello","protocol":"goalbabble-robot","version":1,"name":"t","joints":[{joints}],"q_min":[{q}],"q_max":[1,1{}],"n":2}}"#,
                    if k == 0 { "" } else { ",1" }
                );
                let _ = writeln!(s, "{hello}");
                // Connections stay open and silent: the first command times out.
                open.push(s);
            }
        });
        let mut b = body(&addr);
        let mut x = [0.0; 2];
        let first = b.execute(&[0.0, 0.0], &mut x).unwrap_err();
        assert!(matches!(first, BodyError::Failed(_)), "{first}");
        let e = b.execute(&[0.0, 0.0], &mut x).unwrap_err();
        assert!(
            matches!(&e, BodyError::Protocol(m) if m.contains("came back with m = 3, n = 2 instead of m = 2, n = 2")),
            "{e}"
        );
    }

    #[test]
    fn a_dropped_connection_is_re_established() {
        let addr = robot(|k, id| {
            if k == 2 {
                (0, None)
            } else {
                (0, Some(format!(r#"{{"type":"observed","id":{id},"x":[0,0]}}"#)))
            }
        });
        let mut b = body(&addr);
        let mut x = [0.0; 2];
        b.execute(&[0.0, 0.0], &mut x).unwrap();
        b.execute(&[0.0, 0.0], &mut x).unwrap();
        assert_eq!(b.stats().reconnects, 1);
    }

    #[test]
    fn endpoints_parse_or_say_what_is_expected() {
        assert_eq!(
            Endpoint::parse("tcp://localhost:7878").unwrap(),
            Endpoint::Tcp("localhost:7878".into())
        );
        assert_eq!(
            Endpoint::parse("exec:python3 robot.py --x").unwrap(),
            Endpoint::Exec(vec!["python3".into(), "robot.py".into(), "--x".into()])
        );
        assert!(Endpoint::parse("tcp://nohost")
            .unwrap_err()
            .to_string()
            .contains("tcp://HOST:PORT"));
        assert!(Endpoint::parse("exec:").unwrap_err().to_string().contains("empty"));
        assert!(Endpoint::parse("baxter")
            .unwrap_err()
            .to_string()
            .contains("exec:COMMAND"));
    }
}
