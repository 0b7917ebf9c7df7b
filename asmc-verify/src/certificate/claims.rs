//! The paper's claims by identifier: [`PaperClaim`] names every claim of [`Theorem1`] and
//! [`Theorem2`] (their `ClaimSpec::name` strings), with whether the claim is the paper's
//! statement as printed, as corrected by a reading of `docs/readings.md`, or a bound the
//! framework adds ([`ClaimForm`]).
//!
//! [`Theorem1`]: super::Theorem1
//! [`Theorem2`]: super::Theorem2

use super::{ClaimSpec, THEOREM1_CLAIMS, THEOREM2_CLAIMS};
use serde::{Deserialize, Serialize};

/// Where a claim comes from, and so what its outcome says about the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ClaimForm {
    /// The paper's statement as printed. The crate's tests falsify some of these
    /// ([`PaperClaim::holds_as_stated`] is `false`).
    AsPrinted,
    /// The paper's statement as corrected by reading `reading` of `docs/readings.md`.
    Corrected {
        /// The reading's number (`docs/readings.md#reading-N`).
        reading: u8,
    },
    /// What the proof shows under reading `reading`, not a statement the paper prints
    /// (a restriction or a bound the proof uses).
    FromTheProof {
        /// The reading's number.
        reading: u8,
    },
    /// A trajectory-dependent (a posteriori) bound the framework derives under reading
    /// `reading`: weaker evidence than an a priori bound.
    APosteriori {
        /// The reading's number.
        reading: u8,
    },
}

/// Every claim of the paper's two certificates, in the order of [`THEOREM1_CLAIMS`] then
/// [`THEOREM2_CLAIMS`]; [`PaperClaim::name`] is the identifier in reports.
///
/// ```
/// use asmc_verify::certificate::{ClaimForm, PaperClaim};
/// assert_eq!(PaperClaim::T2_27Reading2.name(), "T2.27.reading2");
/// assert_eq!(PaperClaim::T2_27Reading2.form(), ClaimForm::Corrected { reading: 2 });
/// assert!(!PaperClaim::T2_27Printed.holds_as_stated());
/// assert_eq!(PaperClaim::from_name("T1.17.printed"), Some(PaperClaim::T1_17Printed));
/// ```
#[allow(non_camel_case_types)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum PaperClaim {
    /// `T1.17.printed`: (17) everywhere, as printed (falsified inside the layer, reading 4).
    T1_17Printed,
    /// `T1.17.outside_layer`: (17) where `||sigma|| >= eps` (what the proof shows, reading 4).
    T1_17OutsideLayer,
    /// `T1.17.layer_exact`: (17) with the exact layer term (reading 4).
    T1_17LayerExact,
    /// `T1.17.layer_quarter`: (17) with the layer term bounded by `Kbar h ||f|| eps/4` (reading 4).
    T1_17LayerQuarter,
    /// `T1.envelope.printed`: the comparison lemma's envelope on (17) as printed.
    T1_EnvelopePrinted,
    /// `T1.ultimate.printed`: the printed ultimate bound `varpi`.
    T1_UltimatePrinted,
    /// `T1.envelope.a_posteriori`: the envelope with the layer term (trajectory-dependent).
    T1_EnvelopeAPosteriori,
    /// `T1.ultimate.a_posteriori`: the ultimate bound with the layer term (trajectory-dependent).
    T1_UltimateAPosteriori,
    /// `T2.barrier`: `||e|| < eps_t`, as printed.
    T2Barrier,
    /// `T2.proof_bound`: `||e|| <= eps_t q~/(varrho + q~)` (reading 2's threshold).
    T2ProofBound,
    /// `T2.27.reading2`: (27) with `iota/(1+iota)` (reading 2's correction).
    T2_27Reading2,
    /// `T2.27.printed`: (27) with `varrho/(1+varrho)`, as printed (falsified, reading 2).
    T2_27Printed,
    /// `T2.26`: (26), `Wdot <= 0` above reading 2's threshold.
    T2_26,
}

impl PaperClaim {
    /// Every claim, Theorem 1's then Theorem 2's, in their certificates' index order.
    pub const ALL: [PaperClaim; 13] = [
        PaperClaim::T1_17Printed,
        PaperClaim::T1_17OutsideLayer,
        PaperClaim::T1_17LayerExact,
        PaperClaim::T1_17LayerQuarter,
        PaperClaim::T1_EnvelopePrinted,
        PaperClaim::T1_UltimatePrinted,
        PaperClaim::T1_EnvelopeAPosteriori,
        PaperClaim::T1_UltimateAPosteriori,
        PaperClaim::T2Barrier,
        PaperClaim::T2ProofBound,
        PaperClaim::T2_27Reading2,
        PaperClaim::T2_27Printed,
        PaperClaim::T2_26,
    ];

    /// The claim's spec (its index in its certificate is [`PaperClaim::index`]).
    pub const fn spec(self) -> ClaimSpec {
        let i = self.index();
        if (self as usize) < THEOREM1_CLAIMS.len() {
            THEOREM1_CLAIMS[i]
        } else {
            THEOREM2_CLAIMS[i]
        }
    }

    /// The claim's index in its certificate ([`ClaimSink::check`](super::ClaimSink::check)).
    pub const fn index(self) -> usize {
        let i = self as usize;
        if i < THEOREM1_CLAIMS.len() {
            i
        } else {
            i - THEOREM1_CLAIMS.len()
        }
    }

    /// The identifier in reports (`ClaimReport::name`).
    pub const fn name(self) -> &'static str {
        self.spec().name
    }

    /// The claim named `name`, if it is one of the paper's.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    /// Printed, corrected, from the proof, or a posteriori, with the reading.
    pub const fn form(self) -> ClaimForm {
        use PaperClaim::*;
        match self {
            T1_17Printed | T1_EnvelopePrinted | T1_UltimatePrinted | T2Barrier | T2_27Printed => {
                ClaimForm::AsPrinted
            }
            T1_17OutsideLayer | T1_17LayerExact | T1_17LayerQuarter => {
                ClaimForm::FromTheProof { reading: 4 }
            }
            T1_EnvelopeAPosteriori | T1_UltimateAPosteriori => {
                ClaimForm::APosteriori { reading: 4 }
            }
            T2ProofBound | T2_26 => ClaimForm::FromTheProof { reading: 2 },
            T2_27Reading2 => ClaimForm::Corrected { reading: 2 },
        }
    }

    /// Whether the claim, in the form stated, holds on admissible cases as far as the crate's
    /// tests show: `false` for the two printed statements the tests falsify with a shrunk
    /// counterexample, (17) everywhere (`T1.17.printed`, inside the boundary layer, reading 4)
    /// and (27) with `varrho` (`T2.27.printed`, reading 2). The envelope and ultimate bound
    /// as printed rest on (17): not falsified on the tested cases, but their proof has the
    /// gap of reading 4 (`true` here means "not falsified", not "proved").
    pub const fn holds_as_stated(self) -> bool {
        !matches!(self, PaperClaim::T1_17Printed | PaperClaim::T2_27Printed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every claim of both certificates has its identifier, in index order, and names map back.
    #[test]
    fn paper_claims_are_the_certificates_claims() {
        let names: Vec<&str> = THEOREM1_CLAIMS
            .iter()
            .chain(THEOREM2_CLAIMS.iter())
            .map(|c| c.name)
            .collect();
        let ids: Vec<&str> = PaperClaim::ALL.iter().map(|c| c.name()).collect();
        assert_eq!(names, ids);
        for c in PaperClaim::ALL {
            assert_eq!(PaperClaim::from_name(c.name()), Some(c));
            // A posteriori in the spec exactly when the form says so.
            assert_eq!(
                c.spec().is_a_posteriori,
                matches!(c.form(), ClaimForm::APosteriori { .. })
            );
        }
        assert_eq!(PaperClaim::from_name("T2.27.note2"), None);
    }
}
