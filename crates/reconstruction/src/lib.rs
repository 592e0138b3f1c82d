//! Full-body motion from a few accelerometers and foot ground contacts (dissertation
//! chapter 3; Tautges et al., ACM TOG 2011, for the online lazy neighbourhood graph).
//!
//! The data flow, one module each:
//!
//! - [`sites`]: the sensor sites of Table 3.2 (1 left ankle, 2 right ankle, 3 left wrist,
//!   4 right wrist, 5 lower trunk) on the ASF/BVH joint layouts, and the setups A–H.
//! - [`clip`]: one motion at the analysis rate (25 Hz) with what the knowledge base keeps
//!   per frame: the pose with its heading removed, the root's motion in the heading
//!   frame, virtual accelerations at every site and per-foot contacts. Test inputs are
//!   simulated the same way ([`clip::simulate_input`]).
//! - [`kb`]: the knowledge base — clips of one joint layout, optionally mirrored, stored
//!   compactly and written to / read from bytes (the database keeps them as a derived
//!   entity).
//! - [`index`]: the kd-tree (kiddo) over one setup's feature vectors.
//! - [`graph`]: the online lazy neighbourhood graph with the ground-contact constraint
//!   (GCCMR, §3.4.2).
//! - [`synth`]: pose synthesis by energy minimisation (§3.4.3, Eq. 3.8), Gauss–Newton /
//!   Levenberg–Marquardt in a local PCA space of the candidates.
//! - [`recon`]: the streaming reconstructor (one frame in, one pose out) and the batch run.
//! - [`eval`]: the error measure (RMS joint-position error, root-aligned, cm).
//!
//! The crate knows nothing of wasm, files or SQL; timing comes from a clock the caller
//! passes in, so the same code runs natively and in the browser.

pub mod clip;
pub mod eval;
pub mod graph;
pub mod index;
pub mod kb;
pub mod recon;
pub mod sites;
pub mod synth;

pub use clip::{simulate_input, simulate_input_with, ClipFrames, InputFrames, NoiseModel};
pub use eval::{eval_joints, ErrorReport};
pub use graph::{Graph, GraphParams, ValidGraphParams};
pub use index::FeatureIndex;
pub use kb::{BuildParams, ClipInfo, ClipSource, KnowledgeBase};
pub use recon::{
    default_k, reconstruct, Method, Output, ReconstructParams, Reconstructor, StageTimes,
};
pub use sites::{Setup, Site, SiteMap, SitePlacement};
pub use synth::{SynthesisWeights, Synthesizer};

/// Everything that can go wrong in this crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A kinematics error (resampling, mirroring, a pose that does not fit).
    #[error("{context}: {source}")]
    Kinematics {
        /// What was being done (names the clip).
        context: String,
        /// The cause.
        source: fewimu_kinematics::Error,
    },
    /// A skeleton lacks a joint a sensor site or the knowledge base needs.
    #[error(
        "{what}: no joint for the {site} sensor (looked for {looked_for}); the skeleton's \
         joints: {joints} — name the site's joint in a site map (--sites)"
    )]
    MissingJoint {
        /// The skeleton's owner (clip or test motion).
        what: String,
        /// The site.
        site: &'static str,
        /// What was looked for.
        looked_for: String,
        /// The skeleton's joint names.
        joints: String,
    },
    /// A clip's joints differ from the knowledge base's.
    #[error(
        "{clip}: joint layout differs from the knowledge base's ({detail}); a base and the motions \
         it reconstructs share one skeleton — across skeletons (a Bandai base for HDM05 takes) is \
         not supported yet"
    )]
    Layout {
        /// The clip or skeleton.
        clip: String,
        /// First difference.
        detail: String,
    },
    /// A parameter outside its range.
    #[error("{name} = {value} is out of range: expected {expected}")]
    OutOfRange {
        /// The parameter.
        name: &'static str,
        /// The value given (as text).
        value: String,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// A setup name that is not A–H or a list of site numbers.
    #[error("setup '{0}': expected a letter A–H (Table 3.2) or site numbers like '3 4 5' (1 left ankle, 2 right ankle, 3 left wrist, 4 right wrist, 5 lower trunk)")]
    BadSetup(String),
    /// A site map that cannot be read (not JSON, a key that is not a site, an entry
    /// without a joint, a share outside 0–1).
    #[error("site map: {0}")]
    BadSiteMap(String),
    /// An input frame that does not fit the setup, or holds a non-finite value.
    #[error("input frame {frame}: {detail}")]
    BadInput {
        /// Frame index (0-based) of the stream.
        frame: usize,
        /// What is wrong.
        detail: String,
    },
    /// The knowledge base is empty or too small for the parameters.
    #[error("knowledge base: {0}")]
    Base(String),
    /// Knowledge-base bytes that cannot be read.
    #[error("knowledge-base file, byte {offset}: {detail}")]
    Format {
        /// Byte offset of the problem.
        offset: usize,
        /// What is wrong.
        detail: String,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

pub(crate) fn kin(context: impl Into<String>) -> impl FnOnce(fewimu_kinematics::Error) -> Error {
    let context = context.into();
    move |source| Error::Kinematics { context, source }
}
