//! Sensor sites and setups (dissertation Table 3.2).
//!
//! Sites are numbered as in the table: 1 left ankle, 2 right ankle, 3 left wrist,
//! 4 right wrist, 5 lower trunk. A setup is a set of sites; the standard setup is
//! **E = [3 4 5]** (both wrists and the lower trunk — with ground contacts when the
//! method is GCCMR) and Tautges et al.'s is **H = [1 2 3 4]** (wrists and ankles).
//! The other letters follow the table's progression from one sensor to four
//! (A = [5], B = [3 4], C = [3 5], D = [4 5], F = [1 2], G = [1 2 5]); any other set is
//! written as site numbers (`"1 5"`, `"3,4"`).
//!
//! On a skeleton a site is a joint's frame and an offset in it (the virtual sensor of
//! `fewimu_kinematics::simulate`):
//! - ankle: on the shank (`ltibia` / `LeftLeg`), 90 % of the way from knee to ankle;
//! - wrist: on the forearm (`lradius` / `LeftForeArm`), at the wrist end;
//! - lower trunk: the `lowerback` (`LowerBack`, `Spine`, `Hips`) frame's origin, on the
//!   sacrum.

use crate::{Error, Result};
use fewimu_kinematics::{Skeleton, VirtualSensor};
use nalgebra::Vector3;

/// A sensor site of Table 3.2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Site {
    /// 1: left ankle.
    LeftAnkle = 1,
    /// 2: right ankle.
    RightAnkle = 2,
    /// 3: left wrist.
    LeftWrist = 3,
    /// 4: right wrist.
    RightWrist = 4,
    /// 5: lower trunk.
    LowerTrunk = 5,
}

impl Site {
    /// Every site, in number order.
    pub const ALL: [Site; 5] = [
        Site::LeftAnkle,
        Site::RightAnkle,
        Site::LeftWrist,
        Site::RightWrist,
        Site::LowerTrunk,
    ];

    /// The site's number in Table 3.2 (1–5).
    pub fn number(self) -> usize {
        self as usize
    }

    /// Index 0–4 into per-site arrays.
    pub fn index(self) -> usize {
        self as usize - 1
    }

    /// The site of a number 1–5.
    pub fn from_number(n: usize) -> Option<Site> {
        Site::ALL.get(n.checked_sub(1)?).copied()
    }

    /// `"left ankle"`, …
    pub fn name(self) -> &'static str {
        match self {
            Site::LeftAnkle => "left ankle",
            Site::RightAnkle => "right ankle",
            Site::LeftWrist => "left wrist",
            Site::RightWrist => "right wrist",
            Site::LowerTrunk => "lower trunk",
        }
    }

    /// The site on the other side of the body (the trunk is its own partner).
    pub fn mirrored(self) -> Site {
        match self {
            Site::LeftAnkle => Site::RightAnkle,
            Site::RightAnkle => Site::LeftAnkle,
            Site::LeftWrist => Site::RightWrist,
            Site::RightWrist => Site::LeftWrist,
            Site::LowerTrunk => Site::LowerTrunk,
        }
    }

    /// Candidate `(joint the sensor is fixed to, child joint towards which it is offset,
    /// share of the way to that child)` per naming convention: ASF (CMU, HDM05) first,
    /// then BVH (cgspeed CMU, Mixamo-like).
    fn joints(self) -> &'static [(&'static str, Option<&'static str>, f64)] {
        match self {
            Site::LeftAnkle => &[
                ("ltibia", Some("lfoot"), 0.9),
                ("LeftLeg", Some("LeftFoot"), 0.9),
            ],
            Site::RightAnkle => &[
                ("rtibia", Some("rfoot"), 0.9),
                ("RightLeg", Some("RightFoot"), 0.9),
            ],
            Site::LeftWrist => &[
                ("lradius", Some("lwrist"), 1.0),
                ("LeftForeArm", Some("LeftHand"), 1.0),
            ],
            Site::RightWrist => &[
                ("rradius", Some("rwrist"), 1.0),
                ("RightForeArm", Some("RightHand"), 1.0),
            ],
            Site::LowerTrunk => &[
                ("lowerback", None, 0.0),
                ("LowerBack", None, 0.0),
                ("Spine", None, 0.0),
                ("Hips", None, 0.0),
            ],
        }
    }

    /// Where the site is on `skeleton`; `what` names the skeleton in the error.
    pub fn placement(self, skeleton: &Skeleton, what: &str) -> Result<SitePlacement> {
        for &(joint, child, share) in self.joints() {
            let Some(j) = skeleton.index_of(joint) else {
                continue;
            };
            let offset = match child.and_then(|c| skeleton.index_of(c)) {
                Some(c) => skeleton.joints()[c].offset_in_parent_m * share,
                None if child.is_some() => continue,
                None => Vector3::zeros(),
            };
            return Ok(SitePlacement {
                site: self,
                joint: j,
                offset_in_joint_m: offset,
            });
        }
        Err(Error::MissingJoint {
            what: what.to_owned(),
            site: self.name(),
            looked_for: self
                .joints()
                .iter()
                .map(|(j, c, _)| match c {
                    Some(c) => format!("{j} with child {c}"),
                    None => (*j).to_owned(),
                })
                .collect::<Vec<_>>()
                .join(" or "),
        })
    }
}

/// A site on a particular skeleton.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SitePlacement {
    /// The site.
    pub site: Site,
    /// The joint the sensor is fixed to.
    pub joint: usize,
    /// Position in that joint's frame, metres.
    pub offset_in_joint_m: Vector3<f64>,
}

impl SitePlacement {
    /// The virtual sensor of the kinematics crate.
    pub fn sensor(&self) -> VirtualSensor {
        let mut s = VirtualSensor::at_joint(self.site.name(), self.joint);
        s.offset_in_joint_m = self.offset_in_joint_m;
        s
    }
}

/// Every site on `skeleton`, in site order.
pub fn placements(skeleton: &Skeleton, what: &str) -> Result<[SitePlacement; 5]> {
    let p = Site::ALL.map(|s| s.placement(skeleton, what));
    let [a, b, c, d, e] = p;
    Ok([a?, b?, c?, d?, e?])
}

/// A set of sensor sites, in site order.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Setup {
    /// The letter of Table 3.2, or `None` for a custom set.
    pub letter: Option<char>,
    /// The sites, ascending.
    pub sites: Vec<Site>,
}

/// The setups of Table 3.2 as site numbers.
pub const TABLE_3_2: [(char, &[usize]); 8] = [
    ('A', &[5]),
    ('B', &[3, 4]),
    ('C', &[3, 5]),
    ('D', &[4, 5]),
    ('E', &[3, 4, 5]),
    ('F', &[1, 2]),
    ('G', &[1, 2, 5]),
    ('H', &[1, 2, 3, 4]),
];

impl Setup {
    /// The standard setup E = [3 4 5].
    pub fn standard() -> Setup {
        Setup::parse("E").expect("E is in the table")
    }

    /// `"E"`, `"h"`, `"3 4 5"`, `"[1,2,3,4]"`.
    pub fn parse(text: &str) -> Result<Setup> {
        let t = text.trim();
        if t.len() == 1 {
            let c = t.chars().next().unwrap_or(' ').to_ascii_uppercase();
            if let Some((letter, numbers)) = TABLE_3_2.iter().find(|(l, _)| *l == c) {
                return Ok(Setup {
                    letter: Some(*letter),
                    sites: numbers
                        .iter()
                        .filter_map(|&n| Site::from_number(n))
                        .collect(),
                });
            }
        }
        let mut sites = Vec::new();
        for part in t
            .trim_matches(|c| c == '[' || c == ']')
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|p| !p.is_empty())
        {
            let n: usize = part.parse().map_err(|_| Error::BadSetup(text.to_owned()))?;
            let site = Site::from_number(n).ok_or_else(|| Error::BadSetup(text.to_owned()))?;
            if !sites.contains(&site) {
                sites.push(site);
            }
        }
        if sites.is_empty() {
            return Err(Error::BadSetup(text.to_owned()));
        }
        sites.sort();
        let letter = TABLE_3_2
            .iter()
            .find(|(_, n)| n.iter().copied().eq(sites.iter().map(|s| s.number())))
            .map(|(l, _)| *l);
        Ok(Setup { letter, sites })
    }

    /// Feature dimensions: three accelerations per site.
    pub fn dims(&self) -> usize {
        3 * self.sites.len()
    }

    /// `"E [3 4 5]"` or `"[1 5]"`.
    pub fn label(&self) -> String {
        let numbers: Vec<String> = self.sites.iter().map(|s| s.number().to_string()).collect();
        match self.letter {
            Some(l) => format!("{l} [{}]", numbers.join(" ")),
            None => format!("[{}]", numbers.join(" ")),
        }
    }

    /// The letter, or the site numbers joined by `-` (for file names and JSON).
    pub fn key(&self) -> String {
        match self.letter {
            Some(l) => l.to_string(),
            None => self
                .sites
                .iter()
                .map(|s| s.number().to_string())
                .collect::<Vec<_>>()
                .join("-"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_setups_parse_and_custom_sets_find_their_letter() {
        assert_eq!(
            Setup::parse("e").unwrap().sites,
            vec![Site::LeftWrist, Site::RightWrist, Site::LowerTrunk]
        );
        assert_eq!(Setup::parse("H").unwrap().dims(), 12);
        assert_eq!(Setup::parse("[5 4 3]").unwrap().letter, Some('E'));
        assert_eq!(Setup::parse("1,5").unwrap().letter, None);
        assert_eq!(Setup::parse("1,5").unwrap().key(), "1-5");
        assert!(Setup::parse("Z").is_err());
        assert!(Setup::parse("6").is_err());
        assert!(Setup::parse("").is_err());
        for (l, _) in TABLE_3_2 {
            assert_eq!(Setup::parse(&l.to_string()).unwrap().letter, Some(l));
        }
    }
}
