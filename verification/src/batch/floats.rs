//! JSON has no NaN or ∞, and serde_json writes them as `null`. A record of a run that did not
//! complete holds NaN errors, so the fields that may hold them read `null` back as NaN: with
//! these, a record read from disk is the record that was written, bit for bit (the finite values
//! round-trip exactly with serde_json's `float_roundtrip`). A ±∞ comes back as NaN, which every
//! gate and table already treats as "no value" ([`crate::report::worst`]).

use serde::{Deserialize, Deserializer};

/// An `f64` that reads `null` as NaN.
#[derive(Deserialize)]
#[serde(transparent)]
struct OrNan(Option<f64>);

impl OrNan {
    fn get(self) -> f64 {
        self.0.unwrap_or(f64::NAN)
    }
}

/// A number, or NaN for `null`.
pub fn f64_or_nan<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    OrNan::deserialize(d).map(OrNan::get)
}

/// Named numbers, `null` read as NaN.
pub fn named<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<(String, f64)>, D::Error> {
    let v = Vec::<(String, OrNan)>::deserialize(d)?;
    Ok(v.into_iter().map(|(n, x)| (n, x.get())).collect())
}

/// Named series of numbers, `null` read as NaN.
pub fn named_series<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<(String, Vec<f64>)>, D::Error> {
    let v = Vec::<(String, Vec<OrNan>)>::deserialize(d)?;
    Ok(v.into_iter()
        .map(|(n, xs)| (n, xs.into_iter().map(OrNan::get).collect()))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize, serde::Serialize, Debug)]
    struct Sample {
        #[serde(deserialize_with = "f64_or_nan")]
        x: f64,
        #[serde(deserialize_with = "named")]
        m: Vec<(String, f64)>,
        #[serde(deserialize_with = "named_series")]
        s: Vec<(String, Vec<f64>)>,
    }

    /// NaN goes out as null and comes back as NaN; finite values come back bit for bit,
    /// including the awkward ones (subnormal, the ulp above one, a long decimal expansion).
    #[test]
    fn nan_and_every_finite_value_round_trip() {
        let finite = [
            0.1,
            1.0 + f64::EPSILON,
            5e-324,
            std::f64::consts::PI * 1e-300,
            -2.0 / 3.0,
            f64::MAX,
        ];
        let sample = Sample {
            x: f64::NAN,
            m: finite.iter().map(|&v| ("v".to_string(), v)).collect(),
            s: vec![("s".into(), vec![f64::NAN, 0.3, 1e-17])],
        };
        let text = serde_json::to_string(&sample).unwrap();
        assert!(text.contains("\"x\":null"), "{text}");
        let back: Sample = serde_json::from_str(&text).unwrap();
        assert!(back.x.is_nan());
        for ((_, a), b) in back.m.iter().zip(finite) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert!(back.s[0].1[0].is_nan());
        assert_eq!(back.s[0].1[1..], [0.3, 1e-17]);
    }
}
