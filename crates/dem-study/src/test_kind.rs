//! The lab tests of Table 1 and of the calibration by name: `ucs`, `3pb`, `senb` and
//! `senb-crack`, as study files, run files, run ids, cache fingerprints and `--tests` spell
//! them.

use serde::{Deserialize, Serialize};
use std::fmt;

/// One lab test of a Table 1 or calibration run. Its serde form is its [`name`](Self::name),
/// so run files and fingerprints read as they did when the tests were named by strings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum TestKind {
    /// Uniaxial compression of the 2 x 4 mm specimen (E, nu, UCS), `ucs`.
    #[serde(rename = "ucs")]
    Ucs,
    /// Three-point bending of the 3.6 x 0.75 mm beam (bending strength), `3pb`.
    #[serde(rename = "3pb")]
    ThreePointBending,
    /// SENB with the paper's 0.375 mm slot (K_IC), `senb`.
    #[serde(rename = "senb")]
    Senb,
    /// SENB with a sharp notch (`NotchShape::Crack`: bonds cut along mid-span, zero width)
    /// beside the paper's slot; its toughness is `KIC_sharp_MPa_sqrt_m`. `senb-crack`.
    #[serde(rename = "senb-crack")]
    SharpSenb,
}

impl TestKind {
    /// Every test, in the order a Table 1 study runs them.
    pub const ALL: [TestKind; 4] =
        [TestKind::Ucs, TestKind::ThreePointBending, TestKind::Senb, TestKind::SharpSenb];

    /// The name of the test in files, run ids and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TestKind::Ucs => "ucs",
            TestKind::ThreePointBending => "3pb",
            TestKind::Senb => "senb",
            TestKind::SharpSenb => "senb-crack",
        }
    }

    /// The test called `name`, if there is one.
    pub fn from_name(name: &str) -> Option<TestKind> {
        TestKind::ALL.into_iter().find(|t| t.name() == name)
    }

    /// Whether the test bends a beam (3PB or either SENB) rather than compressing a block.
    pub fn is_bending(self) -> bool {
        self != TestKind::Ucs
    }

    /// Reads the comma-separated list of `--tests` (e.g. `3pb,senb`); the error names an
    /// unknown test and the allowed ones.
    pub fn parse_list(list: &str) -> Result<Vec<TestKind>, crate::StudyError> {
        list.split(',')
            .map(str::trim)
            .map(|n| {
                TestKind::from_name(n).ok_or_else(|| {
                    crate::StudyError::Failed(format!(
                        "--tests: unknown test '{n}' (allowed: {})",
                        TestKind::names()
                    ))
                })
            })
            .collect()
    }

    /// The names of all tests, comma-separated.
    pub(crate) fn names() -> String {
        TestKind::ALL.map(TestKind::name).join(", ")
    }
}

impl fmt::Display for TestKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl From<dem_tests::calibrate::LabTest> for TestKind {
    fn from(t: dem_tests::calibrate::LabTest) -> TestKind {
        use dem_tests::calibrate::LabTest;
        match t {
            LabTest::Ucs => TestKind::Ucs,
            LabTest::ThreePointBending => TestKind::ThreePointBending,
            LabTest::Senb => TestKind::Senb,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_test_serialises_as_its_name_and_reads_back() {
        for t in TestKind::ALL {
            assert_eq!(serde_json::to_string(&t).unwrap(), format!("\"{}\"", t.name()));
            assert_eq!(serde_json::to_string(&t).unwrap(), serde_json::to_string(t.name()).unwrap());
            assert_eq!(serde_json::from_str::<TestKind>(&format!("\"{t}\"")).unwrap(), t);
            assert_eq!(TestKind::from_name(t.name()), Some(t));
        }
        assert_eq!(TestKind::names(), "ucs, 3pb, senb, senb-crack");
    }

    #[test]
    fn a_list_of_names_reads_in_its_order_and_refuses_unknown_names() {
        assert_eq!(
            TestKind::parse_list("senb-crack, 3pb").unwrap(),
            vec![TestKind::SharpSenb, TestKind::ThreePointBending]
        );
        let e = TestKind::parse_list("3pb,sent").unwrap_err().to_string();
        assert_eq!(e, "--tests: unknown test 'sent' (allowed: ucs, 3pb, senb, senb-crack)");
    }
}
