//! gyrolab: a workbench for the random error of MEMS gyroscopes and IMUs.
//!
//! [`core`] holds all computation (headless, tested); [`cli`] the command-line front end;
//! [`gui`] the egui workbench, which only draws what core computes.
//! The method follows Sun, Wen, Zhang, Geng, "Research on random error identification and
//! denoising method of MEMS gyroscope", J. Electronic Measurement and Instrumentation 2017
//! (DOI 10.13382/j.jemi.2017.01.003).

pub mod cli;
pub mod core;
#[cfg(feature = "gui")]
pub mod gui;
