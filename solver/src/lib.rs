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
//! - [`neighbors`]: cell-linked-list neighbour search into compressed rows;
//! - [`approx`]: shape functions N_j and ∇N_j (classic SPH, corrected SPH, MLS, eq. 1–10);
//! - [`physics`]: Tait equation of state and Newtonian stress (eq. 14–17, 38);
//! - [`walls`]: wall geometry and the two wall treatments;
//! - [`simulation`]: the weakly compressible Galerkin step (eq. 29–38);
//! - [`run`]: the one run loop that tests, studies, the CLI and benches share.

pub mod approx;
pub mod kernel;
pub mod mass;
pub mod math;
pub mod neighbors;
pub mod par;
pub mod physics;
pub mod run;
pub mod scene;
pub mod simulation;
pub mod walls;

pub use approx::{ApproxKind, Approximation, Cloud, ShapeError, ShapeFunctions, WeightingKind};
pub use kernel::{Kernel, KernelKind, ScaledKernel};
pub use math::{Tensor, Vector};
pub use neighbors::{CellGrid, NeighborList};
