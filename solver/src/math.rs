//! The math types of the solver, one alias each, generic over the spatial dimension `D`
//! (2 or 3) as a const generic so that 2D and 3D share one code path and one test binary.

/// A point or vector in `D` dimensions.
pub type Vector<const D: usize> = nalgebra::SVector<f64, D>;
/// A `D × D` tensor (velocity gradient, stress, gradient-correction matrix).
pub type Tensor<const D: usize> = nalgebra::SMatrix<f64, D, D>;
