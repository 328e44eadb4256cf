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
mod normal;
mod normal_stream;
mod parallel;
mod real;

pub use error::{BnnError, Result};
pub use layout::{Kind, PAPER_HIDDEN, paper_layer_sizes, validate_layer_sizes};
pub use real::Real;
mod adam;
mod config;
mod dataset;
mod history;
mod model;
mod model_file;
mod packed_kernels;
mod packed_moments;
mod predict;
mod predict_reference;
mod simd;
mod standardise;
mod train;

pub use config::TrainConfig;
pub use dataset::check_dataset;
pub use history::{EpochStats, History, StopReason};
pub use model::Model;
pub use model_file::{FORMAT, FORMAT_VERSION, ModelMetadata};
pub use predict::{Prediction, Predictor};
pub use standardise::Standardiser;
pub use train::train;
