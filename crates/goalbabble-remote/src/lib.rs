//! Real robots for goalbabble: the robot line protocol ([`protocol`]; the reference is the
//! repository's `docs/protocol.md`), the [`RemoteBody`] that drives a robot over it as a
//! [`goalbabble::Body`] ([`client`]), and the robot side ([`server`]) that `goalbabble serve-sim`
//! uses to serve a simulated body.
#![warn(missing_docs)]

pub mod client;
pub mod protocol;
pub mod server;

pub use client::{sanitize, Endpoint, EndpointError, RemoteBody, RemoteOptions, RemoteStats};
pub use protocol::{Hello, PROTOCOL, VERSION};
pub use server::{serve, ServeEnd, ServeOptions};
