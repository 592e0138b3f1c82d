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
//! `fewimu_kinematics::simulate`), found on any of the common naming conventions
//! (`fewimu_kinematics::body`: CMU/HDM05 ASF, CMU BVH, Bandai Namco, Mixamo, `.L`/`_r`…)
//! or given by a [`SiteMap`]:
//! - ankle: on the shank (`ltibia` / `LeftLeg` / `LowerLeg_L`), 90 % of the way from knee
//!   to ankle;
//! - wrist: on the forearm (`lradius` / `LeftForeArm` / `LowerArm_L`), at the wrist end;
//! - lower trunk: the `lowerback` (`LowerBack`, else `Spine`, else the pelvis) frame's
//!   origin, on the sacrum.

use crate::{Error, Result};
use fewimu_kinematics::body::{pelvis, rest_positions_m, side_and_part, Role};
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

    /// Where the site is on `skeleton`, found by the body's roles
    /// (`fewimu_kinematics::body`: any of the common naming conventions); `what` names
    /// the skeleton in the error, which lists the skeleton's joints.
    /// - ankle: on the shank (the knee's joint), 90 % of the way to the foot;
    /// - wrist: on the forearm (the elbow's joint), at the hand's (wrist's) origin;
    /// - lower trunk: the frame of the joint whose part is `lowerback` (ASF `lowerback`,
    ///   BVH `LowerBack`), else `spine`, else the pelvis, at its origin.
    pub fn placement(self, skeleton: &Skeleton, what: &str) -> Result<SitePlacement> {
        self.placement_with(skeleton, what, None)
    }

    /// As [`Site::placement`], with `map`'s entry for this site (if any) taking
    /// precedence over the rules.
    pub fn placement_with(
        self,
        skeleton: &Skeleton,
        what: &str,
        map: Option<&SiteMap>,
    ) -> Result<SitePlacement> {
        let missing = |looked_for: String| Error::MissingJoint {
            what: what.to_owned(),
            site: self.name(),
            looked_for,
            joints: skeleton
                .joints()
                .iter()
                .map(|j| j.name.as_str())
                .collect::<Vec<_>>()
                .join(" "),
        };
        if let Some(entry) = map.and_then(|m| m.get(self)) {
            let j = skeleton
                .index_of(&entry.joint)
                .ok_or_else(|| missing(format!("'{}' (the site map)", entry.joint)))?;
            let offset = match &entry.towards {
                None => Vector3::zeros(),
                Some(c) => {
                    let c = skeleton
                        .index_of(c)
                        .filter(|&c| skeleton.joints()[c].parent == Some(j))
                        .ok_or_else(|| {
                            missing(format!(
                                "'{c}', a child of '{}' (the site map)",
                                entry.joint
                            ))
                        })?;
                    skeleton.joints()[c].offset_in_parent_m * entry.share
                }
            };
            return Ok(SitePlacement {
                site: self,
                joint: j,
                offset_in_joint_m: offset,
            });
        }
        let limb = |joint: Role, child: Role, share: f64| -> Result<SitePlacement> {
            let j = joint.find(skeleton);
            let c = child
                .find(skeleton)
                .filter(|&c| j.is_some() && skeleton.joints()[c].parent == j);
            match (j, c) {
                (Some(j), Some(c)) => Ok(SitePlacement {
                    site: self,
                    joint: j,
                    offset_in_joint_m: skeleton.joints()[c].offset_in_parent_m * share,
                }),
                _ => Err(missing(format!(
                    "the {} joint (ltibia, LeftLeg, LowerLeg_L, …) with the {} joint as its \
                     child",
                    joint.name(),
                    child.name()
                ))),
            }
        };
        use fewimu_kinematics::body::Side::{Left, Right};
        match self {
            Site::LeftAnkle => limb(Role::Knee(Left), Role::Ankle(Left), 0.9),
            Site::RightAnkle => limb(Role::Knee(Right), Role::Ankle(Right), 0.9),
            Site::LeftWrist => limb(Role::Elbow(Left), Role::Wrist(Left), 1.0),
            Site::RightWrist => limb(Role::Elbow(Right), Role::Wrist(Right), 1.0),
            Site::LowerTrunk => {
                let by_part = |part: &str| {
                    skeleton
                        .joints()
                        .iter()
                        .position(|j| side_and_part(&j.name) == (None, part.to_owned()))
                };
                let j = by_part("lowerback")
                    .or_else(|| by_part("spine"))
                    .unwrap_or_else(|| pelvis(skeleton));
                Ok(SitePlacement {
                    site: self,
                    joint: j,
                    offset_in_joint_m: Vector3::zeros(),
                })
            }
        }
    }
}

/// One site's joint in a [`SiteMap`].
#[derive(Debug, Clone, PartialEq)]
pub struct SiteMapEntry {
    /// The joint the sensor is fixed to.
    pub joint: String,
    /// A child of `joint` towards which the sensor sits (`None`: at `joint`'s origin).
    pub towards: Option<String>,
    /// Share of the way to `towards` (0.9 for the ankle, 1 for the wrist).
    pub share: f64,
}

/// Sites on a skeleton the rules do not know, from JSON: an object keyed by site number
/// or name (`"1"`, `"left ankle"`, `"left_ankle"`), each a joint name or
/// `{"joint": …, "towards": …, "share": …}`, e.g.
/// `{"left ankle": {"joint": "shin_L", "towards": "foot_L", "share": 0.9}, "5": "pelvis"}`.
/// Sites it leaves out are found by the rules.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SiteMap {
    entries: [Option<SiteMapEntry>; 5],
}

impl SiteMap {
    /// This site's entry.
    pub fn get(&self, site: Site) -> Option<&SiteMapEntry> {
        self.entries[site.index()].as_ref()
    }

    /// The JSON form, every entry as an object keyed by site name.
    pub fn to_json(&self) -> serde_json::Value {
        let mut obj = serde_json::Map::new();
        for site in Site::ALL {
            if let Some(e) = self.get(site) {
                obj.insert(
                    site.name().to_owned(),
                    serde_json::json!({"joint": e.joint, "towards": e.towards, "share": e.share}),
                );
            }
        }
        serde_json::Value::Object(obj)
    }

    /// Parses the JSON form (see the type's docs).
    pub fn from_json(text: &str) -> Result<SiteMap> {
        let v: serde_json::Value =
            serde_json::from_str(text).map_err(|e| Error::BadSiteMap(format!("not JSON: {e}")))?;
        SiteMap::from_value(&v)
    }

    /// As [`SiteMap::from_json`], from parsed JSON.
    pub fn from_value(v: &serde_json::Value) -> Result<SiteMap> {
        let bad = Error::BadSiteMap;
        let obj = v
            .as_object()
            .ok_or_else(|| bad("expected an object keyed by site".into()))?;
        let mut map = SiteMap::default();
        for (key, val) in obj {
            let k = key.to_ascii_lowercase().replace(['_', '-'], " ");
            let site = k
                .parse::<usize>()
                .ok()
                .and_then(Site::from_number)
                .or_else(|| Site::ALL.into_iter().find(|s| s.name() == k))
                .ok_or_else(|| {
                    bad(format!(
                        "'{key}' is not a site (1–5, left ankle, right ankle, left wrist, \
                         right wrist, lower trunk)"
                    ))
                })?;
            let entry = match val {
                serde_json::Value::String(j) => SiteMapEntry {
                    joint: j.clone(),
                    towards: None,
                    share: 0.0,
                },
                serde_json::Value::Object(o) => {
                    let joint = o
                        .get("joint")
                        .and_then(|j| j.as_str())
                        .ok_or_else(|| bad(format!("'{key}': no \"joint\" name")))?
                        .to_owned();
                    let towards = match o.get("towards") {
                        None | Some(serde_json::Value::Null) => None,
                        Some(t) => Some(
                            t.as_str()
                                .ok_or_else(|| bad(format!("'{key}': \"towards\" is not a name")))?
                                .to_owned(),
                        ),
                    };
                    let share = match o.get("share") {
                        None => 1.0,
                        Some(x) => x
                            .as_f64()
                            .filter(|x| (0.0..=1.0).contains(x))
                            .ok_or_else(|| bad(format!("'{key}': \"share\" must be 0 to 1")))?,
                    };
                    SiteMapEntry {
                        joint,
                        towards,
                        share,
                    }
                }
                _ => return Err(bad(format!("'{key}': expected a joint name or an object"))),
            };
            map.entries[site.index()] = Some(entry);
        }
        Ok(map)
    }
}

/// The lower-trunk sensor's up and forward axes in its own frame (the trunk joint from
/// `sites`, else the rules), from the skeleton's rest pose: up from the trunk joint towards the neck (or head), forward = left × up
/// with left from the right hip to the left. `+y` and `+z` on ASF and CMU BVH; `+x` and
/// `+z` on Bandai Namco, whose bones run along x. The tilt check of the contacts and the
/// contact detector's forward axis take these, so no axis convention is assumed.
pub fn trunk_axes(skeleton: &Skeleton, sites: Option<&SiteMap>) -> (Vector3<f64>, Vector3<f64>) {
    let j = Site::LowerTrunk
        .placement_with(skeleton, "", sites)
        .map_or(0, |p| p.joint);
    let rest = rest_positions_m(skeleton);
    let unit = |d: Vector3<f64>| (d.norm() > 1e-3).then(|| d.normalize());
    let up = Role::Neck
        .find(skeleton)
        .or_else(|| Role::Head.find(skeleton))
        .and_then(|t| unit(rest[t] - rest[j]))
        .unwrap_or_else(Vector3::y);
    use fewimu_kinematics::body::Side::{Left, Right};
    let left = match (
        Role::Hip(Left).find(skeleton),
        Role::Hip(Right).find(skeleton),
    ) {
        (Some(l), Some(r)) => unit(rest[l] - rest[r]),
        _ => None,
    }
    .and_then(|l| unit(l - up * l.dot(&up)))
    .unwrap_or_else(Vector3::x);
    (up, left.cross(&up).normalize())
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
    placements_with(skeleton, what, None)
}

/// Every site on `skeleton`, `map`'s entries first.
pub fn placements_with(
    skeleton: &Skeleton,
    what: &str,
    map: Option<&SiteMap>,
) -> Result<[SitePlacement; 5]> {
    let p = Site::ALL.map(|s| s.placement_with(skeleton, what, map));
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
