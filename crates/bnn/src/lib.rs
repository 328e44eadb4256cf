//! # bayesteer-bnn
//!
//! A hand-written mean-field Gaussian Bayesian neural network trained by
//! maximising the ELBO with the reparameterisation trick (Bayes by backprop),
//! its deterministic twin, Adam, the training loop, Monte Carlo prediction
//! and the safetensors model files. Depends on no other bayesteer crate.
