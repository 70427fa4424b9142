//! The MLS weightings of eq. 7 and eq. 8: how a neighbour's kernel value enters the moment
//! matrix.

/// The MLS weighting: how a neighbour's kernel value enters the moment matrix.
pub trait Weighting: Copy + Default + Send + Sync + 'static {
    const NAME: &'static str;
    /// The factor multiplying W(x − x_j) for a neighbour of volume `volume`.
    fn factor(volume: f64) -> f64;
}

/// W = diag{W(x − x_i)}: classic MLS, eq. 8.
#[derive(Clone, Copy, Debug, Default)]
pub struct KernelWeight;

/// W_V = diag{W(x − x_i) V_i}: MLSRKPM, eq. 7.
#[derive(Clone, Copy, Debug, Default)]
pub struct VolumeWeight;

impl Weighting for KernelWeight {
    const NAME: &'static str = "W";
    #[inline(always)]
    fn factor(_: f64) -> f64 {
        1.0
    }
}

impl Weighting for VolumeWeight {
    const NAME: &'static str = "W_V";
    #[inline(always)]
    fn factor(volume: f64) -> f64 {
        volume
    }
}
