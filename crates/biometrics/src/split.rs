//! The development / held-out split of the subjects (issue 22) and the methods compared.
//!
//! Every feature and parameter choice beyond the dissertation was made on
//! leave-one-subject-out **within the development subjects only**; the held-out subjects
//! were used once, for the final figures (docs/biometrics.md says what was tuned on
//! what). The lists are fixed here, not chosen per run.
//!
//! * SisFall (26 subjects): half, balanced by sex and age group — 4 young women, 4 young
//!   men, 3 women and 2 men over 60 for development; the other 13 held out.
//! * Voisard (10 subjects, 3 women): 5 and 5, two of the women in development.

/// SisFall's development subjects.
pub const SISFALL_DEV: [&str; 13] = [
    "SA01", "SA08", "SA14", "SA16", "SA02", "SA06", "SA11", "SA19", "SE03", "SE08", "SE15", "SE01",
    "SE07",
];

/// SisFall's held-out subjects.
pub const SISFALL_TEST: [&str; 13] = [
    "SA07", "SA12", "SA15", "SA23", "SA04", "SA10", "SA18", "SA21", "SE04", "SE10", "SE06", "SE12",
    "SE13",
];

/// Voisard's development subjects.
pub const VOISARD_DEV: [&str; 5] = ["1", "2", "4", "6", "7"];

/// Voisard's held-out subjects.
pub const VOISARD_TEST: [&str; 5] = ["3", "5", "8", "9", "10"];

/// Which part of a dataset's subjects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Split {
    /// Every subject.
    All,
    /// The development subjects.
    Dev,
    /// The held-out subjects.
    Test,
}

impl Split {
    /// `all`, `dev` or `test`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "all" => Some(Split::All),
            "dev" => Some(Split::Dev),
            "test" => Some(Split::Test),
            _ => None,
        }
    }

    /// Whether `subject` of `dataset` (`sisfall`, `voisard`) is in this part; a subject
    /// in neither list (another dataset, a new subject) is held out.
    pub fn contains(self, dataset: &str, subject: &str) -> bool {
        let dev: &[&str] = match dataset {
            "sisfall" => &SISFALL_DEV,
            "voisard" => &VOISARD_DEV,
            _ => &[],
        };
        let is_dev = dev.iter().any(|d| d.eq_ignore_ascii_case(subject));
        match self {
            Split::All => true,
            Split::Dev => is_dev,
            Split::Test => !is_dev,
        }
    }
}

/// A method: a feature set and how the forest draws its bootstrap samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Method {
    /// `dissertation` or the improved method's name.
    pub name: &'static str,
    /// The feature set.
    pub features: crate::FeatureSet,
    /// Subject-grouped bootstrap ([`crate::ForestParams::group_bootstrap`]).
    pub group_bootstrap: bool,
    /// Largest tree depth (`None`: unlimited).
    pub max_depth: Option<usize>,
}

/// The dissertation's method: the 56 features, bootstrap over steps.
pub const DISSERTATION: Method = Method {
    name: "dissertation",
    features: crate::FeatureSet::All,
    group_bootstrap: false,
    max_depth: None,
};

/// The improved method, as chosen on leave-one-subject-out within the development
/// subjects of both datasets (docs/biometrics.md, "What each change bought"): the
/// gravity-aligned per-step features with the step time relative to the recording's
/// ([`crate::FeatureSet::GaitStep`], 12 columns), bootstrap over steps, unlimited depth.
/// Dropped there: the recording-level measures (mixed: better on one dataset, worse on
/// the other), the 56 beside them (worse on both), the subject-grouped bootstrap and a
/// depth limit of 6 (no consistent change).
pub const GAIT: Method = Method {
    name: "gait",
    features: crate::FeatureSet::GaitStep,
    group_bootstrap: false,
    max_depth: None,
};
