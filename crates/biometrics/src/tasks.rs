//! The estimation tasks of §4.3 and the labels they take from a subject's demographics.
//!
//! | task | classes / value |
//! |---|---|
//! | `gender` | female, male |
//! | `height` | ≤ 170, 171–179, ≥ 180 cm |
//! | `age` | < 40, 40–49, ≥ 50 years |
//! | `height_female`, `height_male`, `age_female`, `age_male` | the same classes within one gender (Table 4.5) |
//! | `age_group` | < 60, ≥ 60 years (SisFall's young adults and over-60s) |
//! | `height_cm`, `age_years` | regression on the value (Tables 4.12–4.13) |
//!
//! Heights are compared after rounding to whole centimetres, so 170.4 cm is "≤ 170".
//! A subject without the value a task needs is left out of it (and counted).

pub use fewimu_kinematics::subject::{Demographics, Gender};

/// A task's label for one subject.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Label {
    /// A class index.
    Class(usize),
    /// A value (cm or years).
    Value(f64),
}

/// One estimation task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Task {
    /// Female / male.
    Gender,
    /// Three height classes.
    Height,
    /// Three age classes.
    Age,
    /// Height classes within one gender.
    HeightWithin(Gender),
    /// Age classes within one gender.
    AgeWithin(Gender),
    /// Young (< 60 years) or over 60 (SisFall's two groups, `SA*` and `SE*`).
    AgeGroup,
    /// Height regression, cm.
    HeightCm,
    /// Age regression, years.
    AgeYears,
}

/// The height class: 0 ≤ 170, 1 171–179, 2 ≥ 180 cm.
pub fn height_class(cm: f64) -> usize {
    let cm = cm.round();
    if cm <= 170.0 {
        0
    } else if cm < 180.0 {
        1
    } else {
        2
    }
}

/// The age from which a subject is in the older group of [`Task::AgeGroup`] (SisFall's
/// `SE` subjects are 60 and over, its `SA` subjects 19–30).
pub const AGE_GROUP_YEARS: f64 = 60.0;

/// The age class: 0 < 40, 1 40–49, 2 ≥ 50 years.
pub fn age_class(years: f64) -> usize {
    if years < 40.0 {
        0
    } else if years < 50.0 {
        1
    } else {
        2
    }
}

impl Task {
    /// Every task, in table order.
    pub const ALL: [Task; 10] = [
        Task::Gender,
        Task::Height,
        Task::Age,
        Task::HeightWithin(Gender::Female),
        Task::HeightWithin(Gender::Male),
        Task::AgeWithin(Gender::Female),
        Task::AgeWithin(Gender::Male),
        Task::AgeGroup,
        Task::HeightCm,
        Task::AgeYears,
    ];

    /// The task's name (`gender`, `height_female`, `age_years`, …).
    pub fn name(self) -> &'static str {
        match self {
            Task::Gender => "gender",
            Task::Height => "height",
            Task::Age => "age",
            Task::HeightWithin(Gender::Female) => "height_female",
            Task::HeightWithin(Gender::Male) => "height_male",
            Task::AgeWithin(Gender::Female) => "age_female",
            Task::AgeWithin(Gender::Male) => "age_male",
            Task::AgeGroup => "age_group",
            Task::HeightCm => "height_cm",
            Task::AgeYears => "age_years",
        }
    }

    /// The task called `name`.
    pub fn parse(name: &str) -> Option<Self> {
        Task::ALL.into_iter().find(|t| t.name() == name)
    }

    /// Whether the task is a regression.
    pub fn is_regression(self) -> bool {
        matches!(self, Task::HeightCm | Task::AgeYears)
    }

    /// The class names of a classification (empty for a regression).
    pub fn classes(self) -> &'static [&'static str] {
        match self {
            Task::Gender => &["female", "male"],
            Task::Height | Task::HeightWithin(_) => &["≤170 cm", "171–179 cm", "≥180 cm"],
            Task::Age | Task::AgeWithin(_) => &["<40 y", "40–49 y", "≥50 y"],
            Task::AgeGroup => &["<60 y", "≥60 y"],
            Task::HeightCm | Task::AgeYears => &[],
        }
    }

    /// The unit of a regression (`cm`, `years`), or `""`.
    pub fn unit(self) -> &'static str {
        match self {
            Task::HeightCm => "cm",
            Task::AgeYears => "years",
            _ => "",
        }
    }

    /// The classification whose classes stratify this task's folds: itself, or the
    /// height/age classes for the regressions.
    pub fn strata(self) -> Task {
        match self {
            Task::HeightCm => Task::Height,
            Task::AgeYears => Task::Age,
            t => t,
        }
    }

    /// The subject's label, or `None` when the subject is not in the task (a value is
    /// missing, or the gender is the other one).
    pub fn label(self, d: &Demographics) -> Option<Label> {
        let within = |g: Gender| d.gender == Some(g);
        match self {
            Task::Gender => d.gender.map(|g| Label::Class(g as usize)),
            Task::Height => d.height_cm.map(|h| Label::Class(height_class(h))),
            Task::Age => d.age_years.map(|a| Label::Class(age_class(a))),
            Task::HeightWithin(g) => d
                .height_cm
                .filter(|_| within(g))
                .map(|h| Label::Class(height_class(h))),
            Task::AgeWithin(g) => d
                .age_years
                .filter(|_| within(g))
                .map(|a| Label::Class(age_class(a))),
            Task::AgeGroup => d
                .age_years
                .map(|a| Label::Class(usize::from(a >= AGE_GROUP_YEARS))),
            Task::HeightCm => d.height_cm.map(Label::Value),
            Task::AgeYears => d.age_years.map(Label::Value),
        }
    }
}
