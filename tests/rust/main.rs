//! Integration tests of the pure-Rust core, one module per area.

// Tests may unwrap and panic (STYLE.md section 4), and cast small test indices freely.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::cast_possible_truncation,
    clippy::cast_possible_wrap,
    clippy::cast_sign_loss,
    clippy::cast_lossless
)]

mod issue_22_parts_and_limits;
mod matching;
mod response;
mod sim;
mod sim_elbows;
mod stream;
