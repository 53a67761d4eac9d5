//! Real robots: the line protocol ([`protocol`]), the [`RemoteBody`] that drives a robot over it
//! ([`client`]) and the robot side ([`server`]) that `goalbabble serve-sim` uses to serve a
//! simulated body.

pub mod client;
pub mod protocol;
pub mod server;

pub use client::{Endpoint, RemoteBody, RemoteOptions, RemoteStats};
pub use protocol::{Hello, PROTOCOL, VERSION};
pub use server::{serve, ServeEnd, ServeOptions};
