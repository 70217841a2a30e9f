//! Validated inputs: the attacker's duration bound (κ, ρ) of Assumption 1 and the protocol's
//! slot lengths Δⁱ, plus the validators for ε and the holds Tⁱ used by the simulator.
//!
//! "Parse, don't validate twice": once a [`DurationBound`] or [`Params`] exists it satisfies
//!
//! ```text
//! κ ≥ 0, 0 < ρ < 1            Assumption:duration_sync (eq:attack-duration-condition)
//! Δⁱ > 0                      Def:Communication
//! ε > 0                       eq:finalset
//! 0 < Tⁱ < min(ε/(2dⁱ), Δⁱ)   Theorem:consensus (and KeyLemma needs Tⁱ < Δⁱ)
//! ```
//!
//! Every error names the parameter, its value and the hypothesis it breaks, e.g.
//! `rho = 1 is outside (0, 1) required by Assumption 1 (eq:attack-duration-condition)`.

use crate::exact::{parse_rational, rational_string, ParseNumberError};
use num_rational::BigRational;
use num_traits::{One, Signed};

/// A parameter that could not be read or breaks a hypothesis of the paper.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ParamError {
    /// The text is not an exact number.
    #[error(
        "{name} = {} cannot be read: {source}",
        crate::exact::quote_input(input)
    )]
    Parse {
        /// Parameter name as the user knows it (`rho`, `delta[2]`, …).
        name: String,
        /// What the user wrote.
        input: String,
        /// Why it is not a number.
        source: ParseNumberError,
    },
    /// The number breaks a hypothesis of the paper.
    #[error("{name} = {value} {requirement}")]
    Hypothesis {
        /// Parameter name.
        name: String,
        /// Its exact value, as `p/q`.
        value: String,
        /// The rest of the sentence: "is outside (0, 1) required by …".
        requirement: String,
    },
    /// Any other inconsistency between inputs (e.g. M > N).
    #[error("{name}: {message}")]
    Inconsistent {
        /// Parameter name.
        name: String,
        /// Explanation.
        message: String,
    },
}

/// Parse the parameter `name` from `input`, naming it in the error.
///
/// # Errors
/// [`ParamError::Parse`].
pub fn parse_param(name: &str, input: &str) -> Result<BigRational, ParamError> {
    parse_rational(input).map_err(|source| ParamError::Parse {
        name: name.to_string(),
        input: input.to_string(),
        source,
    })
}

/// `p/q`, or for very long values an approximate decimal (`≈ 1.0e-4000`) so that messages
/// stay readable.
pub fn short_rational(value: &BigRational) -> String {
    short_rational_within(value, 60)
}

/// `p/q` when it has at most `max_len` characters, else an approximate decimal
/// (`≈ 1.000e-4000`), for labels and messages.
pub fn short_rational_within(value: &BigRational, max_len: usize) -> String {
    let s = rational_string(value);
    if s.len() <= max_len {
        return s;
    }
    let sign = if value.numer().sign() == num_bigint::Sign::Minus {
        "-"
    } else {
        ""
    };
    // log10 |p/q| from the digit counts and leading digits (approximate, for display only).
    let lead = |d: &str| -> f64 {
        let d = d.trim_start_matches('-');
        let head: f64 = d[..d.len().min(15)].parse().unwrap_or(1.0);
        head.log10() + (d.len() as f64 - d.len().min(15) as f64)
    };
    let l = lead(&value.numer().to_string()) - lead(&value.denom().to_string());
    let e = l.floor();
    format!("≈ {sign}{:.3}e{}", 10f64.powf(l - e), e as i64)
}

fn hypothesis(name: &str, value: &BigRational, requirement: impl Into<String>) -> ParamError {
    ParamError::Hypothesis {
        name: name.to_string(),
        value: short_rational(value),
        requirement: requirement.into(),
    }
}

/// κ ≥ 0 (Assumption:duration_sync).
///
/// # Errors
/// [`ParamError::Hypothesis`] when κ < 0.
pub fn check_kappa(name: &str, kappa: &BigRational) -> Result<(), ParamError> {
    if kappa.is_negative() {
        return Err(hypothesis(
            name,
            kappa,
            "is negative; Assumption 1 (eq:attack-duration-condition) requires kappa >= 0",
        ));
    }
    Ok(())
}

/// 0 < ρ < 1 (Assumption:duration_sync).
///
/// # Errors
/// [`ParamError::Hypothesis`] when ρ ∉ (0, 1).
pub fn check_rho(name: &str, rho: &BigRational) -> Result<(), ParamError> {
    if !rho.is_positive() || *rho >= BigRational::one() {
        return Err(hypothesis(
            name,
            rho,
            "is outside (0, 1) required by Assumption 1 (eq:attack-duration-condition)",
        ));
    }
    Ok(())
}

/// Δ > 0 (Def:Communication).
///
/// # Errors
/// [`ParamError::Hypothesis`] when Δ ≤ 0.
pub fn check_delta(name: &str, delta: &BigRational) -> Result<(), ParamError> {
    if !delta.is_positive() {
        return Err(hypothesis(
            name,
            delta,
            "must be > 0 (Def:Communication: attempts are uniform on [kΔ, (k+1)Δ))",
        ));
    }
    Ok(())
}

/// ε > 0 (eq:finalset).
///
/// # Errors
/// [`ParamError::Hypothesis`] when ε ≤ 0.
pub fn check_epsilon(name: &str, epsilon: &BigRational) -> Result<(), ParamError> {
    if !epsilon.is_positive() {
        return Err(hypothesis(
            name,
            epsilon,
            "must be > 0 (eq:finalset: D_ε is defined for ε > 0)",
        ));
    }
    Ok(())
}

/// 0 < T < min(ε/(2d), Δ) (Theorem:consensus; T < Δ is the hypothesis of KeyLemma).
///
/// # Errors
/// [`ParamError::Hypothesis`] naming the bound that is broken.
pub fn check_hold(
    name: &str,
    hold: &BigRational,
    epsilon: &BigRational,
    degree: usize,
    delta: &BigRational,
) -> Result<(), ParamError> {
    let d = BigRational::from_integer(degree.max(1).into());
    let eps_bound = epsilon / (BigRational::from_integer(2.into()) * d);
    let bound = if eps_bound < *delta {
        eps_bound
    } else {
        delta.clone()
    };
    if !hold.is_positive() || *hold >= bound {
        return Err(hypothesis(
            name,
            hold,
            format!(
                "must satisfy 0 < T < min(ε/(2d), Δ) = min({}, {}) = {} (Theorem:consensus; d = {degree})",
                rational_string(&(epsilon / (BigRational::from_integer(2.into()) * BigRational::from_integer(degree.max(1).into())))),
                rational_string(delta),
                rational_string(&bound)
            ),
        ));
    }
    Ok(())
}

/// Largest γ = ⌊Δ̲/Δ⌋ + 1 (eq:gamma-def) accepted: 2^40 ≈ 1.1·10¹² attempts per window keeps
/// every certified enclosure (q^γ, horizons ≈ 1/q^γ windows) within the dyadic exponent range.
pub const MAX_GAMMA_LOG2: u64 = 40;

/// The attacker's duration bound of Assumption 1: |Ā(τ, t)| ≤ κ + ρ(t − τ).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DurationBound {
    kappa: BigRational,
    rho: BigRational,
}

impl DurationBound {
    /// Validate κ ≥ 0 and 0 < ρ < 1.
    ///
    /// # Errors
    /// [`ParamError::Hypothesis`].
    pub fn new(kappa: BigRational, rho: BigRational) -> Result<Self, ParamError> {
        check_kappa("kappa", &kappa)?;
        check_rho("rho", &rho)?;
        Ok(Self { kappa, rho })
    }

    /// A bound that is not checked against Assumption 1 (for runs explicitly marked as outside
    /// the hypotheses). κ must still be ≥ 0 and ρ ≥ 0 for the budget to make sense.
    ///
    /// # Errors
    /// [`ParamError::Hypothesis`] when κ < 0 or ρ < 0.
    pub fn new_unchecked(kappa: BigRational, rho: BigRational) -> Result<Self, ParamError> {
        check_kappa("kappa", &kappa)?;
        if rho.is_negative() {
            return Err(hypothesis("rho", &rho, "must be >= 0"));
        }
        Ok(Self { kappa, rho })
    }

    /// κ.
    pub fn kappa(&self) -> &BigRational {
        &self.kappa
    }

    /// ρ.
    pub fn rho(&self) -> &BigRational {
        &self.rho
    }

    /// Whether 0 < ρ < 1 (false only for bounds made with [`DurationBound::new_unchecked`]).
    pub fn within_assumption1(&self) -> bool {
        self.rho.is_positive() && self.rho < BigRational::one()
    }

    /// Δ̲ = κ/(1 − ρ), the longest continuous jamming Assumption 1 allows.
    ///
    /// # Panics
    /// If ρ = 1 (impossible for a bound made with [`DurationBound::new`]).
    #[doc(alias = "delta_low")]
    pub fn longest_jam(&self) -> BigRational {
        &self.kappa / (BigRational::one() - &self.rho)
    }
}

/// Inputs of the analytic bounds: (κ, ρ) and one or several slot lengths Δⁱ.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Params {
    bound: DurationBound,
    deltas: Vec<BigRational>,
}

impl Params {
    /// Validate every input.
    ///
    /// # Errors
    /// [`ParamError`] naming the first parameter that breaks a hypothesis.
    pub fn new(
        kappa: BigRational,
        rho: BigRational,
        deltas: Vec<BigRational>,
    ) -> Result<Self, ParamError> {
        let bound = DurationBound::new(kappa, rho)?;
        if deltas.is_empty() {
            return Err(ParamError::Inconsistent {
                name: "delta".into(),
                message: "at least one slot length Δ is required".into(),
            });
        }
        for (i, d) in deltas.iter().enumerate() {
            let name = if deltas.len() == 1 {
                "delta".to_string()
            } else {
                format!("delta[{}]", i + 1)
            };
            check_delta(&name, d)?;
            // γ = ⌊Δ̲/Δ⌋ + 1 (computed in `bounds::window`) is ≥ 2^40 iff Δ̲/Δ ≥ 2^40 − 1.
            let ratio = bound.longest_jam() / d;
            let limit = BigRational::from_integer(
                (num_bigint::BigInt::from(1) << MAX_GAMMA_LOG2) - num_bigint::BigInt::from(1),
            );
            if ratio >= limit {
                return Err(ParamError::Hypothesis {
                    name,
                    value: short_rational(d),
                    requirement: format!(
                        "gives Δ̲/Δ = κ/((1−ρ)Δ) ≥ 2^{MAX_GAMMA_LOG2} − 1, so γ = ⌊Δ̲/Δ⌋ + 1 attempts per window (eq:gamma-def) is above the supported 2^{MAX_GAMMA_LOG2}"
                    ),
                });
            }
        }
        Ok(Self { bound, deltas })
    }

    /// Parse and validate from strings (`delta` may list several comma-separated values).
    ///
    /// # Errors
    /// [`ParamError`].
    pub fn parse(kappa: &str, rho: &str, delta: &str) -> Result<Self, ParamError> {
        let kappa = parse_param("kappa", kappa)?;
        let rho = parse_param("rho", rho)?;
        let parts: Vec<&str> = delta.split(',').collect();
        let mut deltas = Vec::with_capacity(parts.len());
        for (i, p) in parts.iter().enumerate() {
            let name = if parts.len() == 1 {
                "delta".to_string()
            } else {
                format!("delta[{}]", i + 1)
            };
            deltas.push(parse_param(&name, p)?);
        }
        Self::new(kappa, rho, deltas)
    }

    /// The attacker's duration bound.
    pub fn bound(&self) -> &DurationBound {
        &self.bound
    }

    /// κ.
    pub fn kappa(&self) -> &BigRational {
        self.bound.kappa()
    }

    /// ρ.
    pub fn rho(&self) -> &BigRational {
        self.bound.rho()
    }

    /// The slot lengths Δⁱ, one per agent (or a single common Δ).
    pub fn deltas(&self) -> &[BigRational] {
        &self.deltas
    }

    /// The common Δ when every agent uses the same slot length (the setting of
    /// subsec:Consensus-Under-Communication-Aw, where Lemma 2 is a theorem).
    pub fn common_delta(&self) -> Option<&BigRational> {
        let first = &self.deltas[0];
        self.deltas.iter().all(|d| d == first).then_some(first)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_parameter_value_and_hypothesis() {
        let e = Params::parse("0.2", "1", "0.001").unwrap_err();
        assert_eq!(
            e.to_string(),
            "rho = 1 is outside (0, 1) required by Assumption 1 (eq:attack-duration-condition)"
        );
        let e = Params::parse("-0.1", "0.5", "0.001").unwrap_err();
        assert!(e.to_string().starts_with("kappa = -1/10 is negative"));
        let e = Params::parse("0.1", "0.5", "0.001,0,0.2").unwrap_err();
        assert!(e.to_string().starts_with("delta[2] = 0 must be > 0"), "{e}");
        let e = Params::parse("0.1", "abc", "0.001").unwrap_err();
        assert!(
            e.to_string().starts_with("rho = \"abc\" cannot be read"),
            "{e}"
        );
    }

    #[test]
    fn hold_message_names_theorem1() {
        let r = |s: &str| parse_rational(s).unwrap();
        let e = check_hold("T", &r("0.0015"), &r("0.02"), 2, &r("0.001")).unwrap_err();
        let s = e.to_string();
        assert!(
            s.starts_with("T = 3/2000 must satisfy 0 < T < min(ε/(2d), Δ)"),
            "{s}"
        );
        assert!(s.contains("(Theorem:consensus"), "{s}");
        assert!(check_hold("T", &r("0.0009"), &r("0.02"), 2, &r("0.001")).is_ok());
        // ε/(2d) binding: ε = 0.002, d = 2 → 1/2000
        assert!(check_hold("T", &r("0.0006"), &r("0.002"), 2, &r("0.001")).is_err());
    }

    #[test]
    fn common_delta() {
        assert!(Params::parse("0.2", "0.8", "0.001")
            .unwrap()
            .common_delta()
            .is_some());
        assert!(Params::parse("0.2", "0.8", "0.001,0.002")
            .unwrap()
            .common_delta()
            .is_none());
        assert_eq!(
            Params::parse("0.2", "0.8", "0.001")
                .unwrap()
                .bound()
                .longest_jam(),
            BigRational::one()
        );
    }
}
