//! # galsph
//!
//! Galerkin smoothed particle hydrodynamics with moving-least-squares shape functions, after
//! Cueto-Felgueroso, Colominas, Mosqueira, Navarrina & Casteleiro, *Fluid flow simulation by
//! Lagrangian particle methods*, ECCOMAS 2004 (equation numbers in the docs are that paper's).
//!
//! Units are SI throughout: metres, seconds, kilograms, pascals.
//!
//! The parts, in the order a step uses them:
//! - [`kernel`]: smoothing kernels W(r, h), support stated in units of h;
//! - [`neighbours`]: cell-linked-list neighbour search into compressed rows;
//! - [`approx`]: shape functions N_j and ∇N_j (classic SPH, corrected SPH, MLS, eq. 1–10);
//! - [`physics`]: Tait equation of state and Newtonian stress (eq. 14–17, 38);
//! - [`walls`]: wall geometry and the two wall treatments;
//! - [`inlet`]: gates through which fluid enters at a prescribed velocity;
//! - [`simulation`]: the weakly compressible Galerkin step (eq. 29–38), a list of passes in
//!   the order it runs them: neighbours, wall state, volumes and shape functions (eq. 1–10),
//!   pressure and stress (eq. 14–16), internal force with the body force and boundary term
//!   (eq. 32–33), mass treatment (eq. 30–31), artificial viscosity and hourglass control
//!   (stabilisers), time step (eq. 37–38), kick (eq. 34), continuity and interpolated velocity
//!   (eq. 29, 36), density diffusion (a stabiliser), drift (eq. 35–36), particle shifting (a
//!   regulariser), inlets, wall penetrations
//!   (counted before any correction), wall clearance (a safeguard), state checks;
//!   the safeguards the paper does not have are listed in [`simulation::safeguards`];
//! - [`scene`]: the typed, validated description of a run (TOML files, or built in code);
//! - [`run`]: the one run loop that tests, studies, the CLI and benches share.

// The module docs name the step's passes and safeguards, which are crate-private functions:
// `cargo doc --document-private-items` resolves those links.
#![allow(rustdoc::private_intra_doc_links)]

pub mod approx;
pub mod inlet;
pub mod kernel;
pub mod mass;
pub mod math;
pub mod method;
pub mod neighbours;
pub mod par;
pub mod periodic;
pub mod physics;
pub mod run;
pub mod scene;
pub mod simulation;
pub mod walls;

pub use approx::{ApproxKind, Approximation, Cloud, ShapeError, ShapeFunctions, WeightingKind};
pub use kernel::{Kernel, KernelKind, ScaledKernel};
pub use math::{Tensor, Vector};
pub use neighbours::{CellGrid, NeighbourList};
