//! # bayesteer-bnn
//!
//! A hand-written mean-field Gaussian Bayesian neural network trained by
//! maximising the ELBO with the reparameterisation trick (Bayes by backprop),
//! its deterministic twin, Adam, the training loop, Monte Carlo prediction
//! and the safetensors model files. Depends on no other bayesteer crate.

mod activation;
mod elbo;
mod error;
mod gemm;
mod layer_bayes;
mod layer_dense;
mod layout;
mod network;
mod parallel;
mod real;

pub use error::{BnnError, Result};
pub use layout::{Kind, PAPER_HIDDEN, paper_layer_sizes, validate_layer_sizes};
pub use real::Real;
