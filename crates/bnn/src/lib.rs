//! # bayesteer-bnn
//!
//! A hand-written mean-field Gaussian Bayesian neural network trained by
//! maximising the ELBO with the reparameterisation trick (Bayes by backprop),
//! its deterministic twin, MC dropout and deep ensembles of the twin, Adam,
//! the training loop, every estimator behind one [`Predictor`] (Monte
//! Carlo, moment propagation, dropout masks, ensemble members, input
//! novelty) and the safetensors model files. Depends on no other bayesteer
//! crate.

mod activation;
mod calibration;
mod checkpoint;
mod classifier;
mod dropout;
mod elbo;
mod error;
mod fit;
mod gemm;
mod layer_bayes;
mod layer_dense;
mod layout;
mod moments_check;
mod network;
mod normal;
mod normal_stream;
mod novelty;
mod parallel;
mod real;
mod relu_moments;
mod restandardise;
mod risk;

pub use calibration::{Calibration, EstimatorCalibration};
pub use classifier::{Classifier, ClassifierConfig, ClassifierFit, roc_auc};
pub use error::{BnnError, Result};
pub use layout::{Kind, PAPER_HIDDEN, paper_layer_sizes, validate_layer_sizes};
pub use moments_check::{MomentsAgreement, moments_agreement};
pub use real::Real;
mod adam;
mod config;
mod dataset;
mod history;
mod model;
mod model_file;
mod model_header;
mod packed_kernels;
mod packed_moments;
mod predict;
mod predict_dropout;
mod predict_ensemble;
mod predict_moments;
mod predict_reference;
mod prediction;
mod rowvec;
mod simd;
mod standardise;
mod train;

pub use checkpoint::Checkpointing;
pub use config::TrainConfig;
pub use dataset::check_dataset;
pub use history::{EpochStats, History, StopReason};
pub use model::Model;
pub use model_file::{FORMAT, FORMAT_VERSION, ModelMetadata};
pub use novelty::{Novelty, NoveltyParams, NoveltyScore, RIDGE as NOVELTY_RIDGE};
pub use predict::Predictor;
pub use prediction::{Estimator, Prediction, Signals};
pub use risk::{FEATURES as RISK_FEATURES, RiskPredictor, RiskRows, RiskScratch};
pub use standardise::Standardiser;
pub use train::{train, train_checkpointed, train_from, validation_rows};
