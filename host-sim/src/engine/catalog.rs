//! The one table of names: what each condition, group and metric is called
//! in files, reports and figures, and the colour, marker and dash pattern a
//! condition is drawn with.
//! Everything else carries the enums; adding a selection scheme to the core
//! means one more arm in [`Condition::info`].

use intent_core::{SelectionScheme, Space};
use serde::Serialize;

/// What one run of a trial is: the controller with a mode-selection scheme,
/// or the user alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum Condition {
    /// The shared-control controller with this mode-selection scheme.
    Scheme(SelectionScheme),
    /// The same with stall-aware selection (SPEC §12, `<S>-S`): only modes
    /// with an unsettled dimension are scored.
    StallAware(SelectionScheme),
    /// The no-assistance control: the user alone on GRD's mode switching,
    /// with `alpha = 0` (no blending).
    Unassisted,
}

/// How a condition is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConditionInfo {
    /// Name in files and reports (the paper's abbreviation for a scheme).
    pub name: &'static str,
    /// Colour in figures (RGB, from Okabe and Ito's palette).
    pub colour: (u8, u8, u8),
    /// Marker shape in figures.
    pub marker: Marker,
    /// Dash pattern of its lines in figures (dash and gap, in points);
    /// `None`: solid.
    pub dash: Option<(u8, u8)>,
}

/// A marker shape in figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A filled circle.
    Circle,
    /// A filled triangle, point up.
    Triangle,
    /// A filled triangle, point down.
    TriangleDown,
    /// A filled square.
    Square,
    /// A filled diamond.
    Diamond,
    /// A filled plus sign.
    Plus,
    /// A filled diagonal cross.
    Cross,
}

impl Condition {
    /// The greedy baseline every paired test compares against.
    pub const BASELINE: Condition = Condition::Scheme(SelectionScheme::Greedy);

    /// Name and colour. The match is exhaustive, so a scheme added to the
    /// core does not compile here until it has its entry.
    pub const fn info(self) -> ConditionInfo {
        // Okabe and Ito's colour-blind-safe palette, each with its own marker
        // and dash pattern, so no scheme is told apart by colour alone.
        let (name, colour, marker, dash) = match self {
            Condition::Scheme(s) => {
                let (colour, marker, dash) = match s {
                    SelectionScheme::Greedy => ((0, 0, 0), Marker::Circle, None),
                    SelectionScheme::Entropy => ((213, 94, 0), Marker::Triangle, Some((6, 3))),
                    SelectionScheme::EntropyArgmax => {
                        ((230, 159, 0), Marker::TriangleDown, Some((2, 2)))
                    }
                    SelectionScheme::Kl => ((0, 114, 178), Marker::Square, Some((10, 3))),
                    SelectionScheme::Heuristic => ((0, 158, 115), Marker::Diamond, Some((3, 3))),
                    SelectionScheme::Adaptive => ((204, 121, 167), Marker::Plus, Some((8, 2))),
                };
                (s.abbreviation(), colour, marker, dash)
            }
            // The stall-aware forms keep their scheme's colour, with a
            // marker and a dash pattern of their own.
            Condition::StallAware(s) => {
                let (name, colour, marker, dash) = match s {
                    SelectionScheme::Greedy => ("GRD-S", (0, 0, 0), Marker::Square, Some((12, 2))),
                    SelectionScheme::Entropy => {
                        ("ENT-S", (213, 94, 0), Marker::Diamond, Some((12, 2)))
                    }
                    SelectionScheme::EntropyArgmax => {
                        ("ENT-MAX-S", (230, 159, 0), Marker::Square, Some((12, 2)))
                    }
                    SelectionScheme::Kl => ("KL-S", (0, 114, 178), Marker::Circle, Some((12, 2))),
                    SelectionScheme::Heuristic => {
                        ("HEU-S", (0, 158, 115), Marker::Circle, Some((12, 2)))
                    }
                    SelectionScheme::Adaptive => {
                        ("ADA-S", (204, 121, 167), Marker::Cross, Some((12, 2)))
                    }
                };
                (name, colour, marker, dash)
            }
            Condition::Unassisted => ("USER", (86, 180, 233), Marker::Cross, Some((1, 2))),
        };
        ConditionInfo {
            name,
            colour,
            marker,
            dash,
        }
    }

    /// Name in files and reports.
    pub const fn name(self) -> &'static str {
        self.info().name
    }

    /// The selection scheme the controller runs (GRD for the user alone).
    pub const fn scheme(self) -> SelectionScheme {
        match self {
            Condition::Scheme(s) | Condition::StallAware(s) => s,
            Condition::Unassisted => SelectionScheme::Greedy,
        }
    }

    /// Whether the autonomy may blend in (false for the user alone).
    pub const fn assisted(self) -> bool {
        matches!(self, Condition::Scheme(_) | Condition::StallAware(_))
    }

    /// Whether mode selection is stall-aware.
    pub const fn stall_aware(self) -> bool {
        matches!(self, Condition::StallAware(_))
    }

    /// Whether this is a scheme without the stall-aware filter: the
    /// conditions of the paper's claims and of the omnibus tests.
    pub const fn is_plain_scheme(self) -> bool {
        matches!(self, Condition::Scheme(_))
    }
}

/// The tasks of the arm study (paper §V-C).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Task {
    /// Four goals with the same orientation.
    SameOrientation,
    /// Five goals with different orientations.
    DifferentOrientations,
}

impl Task {
    /// Both, in the paper's order.
    pub const ALL: [Task; 2] = [Task::SameOrientation, Task::DifferentOrientations];

    /// Goals per trial.
    pub const fn n_goals(self) -> usize {
        match self {
            Task::SameOrientation => 4,
            Task::DifferentOrientations => 5,
        }
    }
}

/// What a study's trials are grouped by: a space (point robots) or a task
/// (the arm).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum Group {
    /// A point-robot space.
    Space(Space),
    /// An arm task.
    Task(Task),
}

impl Group {
    /// Name in files (`r2`, `same_orientation`, ...).
    pub const fn name(self) -> &'static str {
        match self {
            Group::Space(s) => s.name(),
            Group::Task(Task::SameOrientation) => "same_orientation",
            Group::Task(Task::DifferentOrientations) => "different_orientations",
        }
    }

    /// Title in reports and figures.
    pub const fn title(self) -> &'static str {
        match self {
            Group::Space(Space::R2) => "R2",
            Group::Space(Space::R3) => "R3",
            Group::Space(Space::Se2) => "SE(2)",
            Group::Space(Space::Se3) => "SE(3)",
            Group::Task(Task::SameOrientation) => "4 goals, same orientation",
            Group::Task(Task::DifferentOrientations) => "5 goals, different orientations",
        }
    }

    /// A small integer unique to the group, for seeding.
    pub const fn id(self) -> u64 {
        match self {
            Group::Space(Space::R2) => 0,
            Group::Space(Space::R3) => 1,
            Group::Space(Space::Se2) => 2,
            Group::Space(Space::Se3) => 3,
            Group::Task(Task::SameOrientation) => 100,
            Group::Task(Task::DifferentOrientations) => 110,
        }
    }
}

/// A per-trial measure of one run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Metric {
    /// First step with `alpha > 0` toward the intended goal, as a fraction of
    /// the steps run (1 when never).
    Onset,
    /// Fraction of steps with `alpha > 0` toward the intended goal.
    TotalAssistance,
    /// Fraction of steps whose unique most probable goal is the intended one.
    Accuracy,
    /// Onset in seconds (the protocol's full duration when never).
    OnsetSeconds,
    /// Seconds until the stop rule held (infinite when never reached).
    TimeToGoal,
    /// Mode changes the controller made.
    ModeSwitches,
}

impl Metric {
    /// The paper's three, in its order (Figs 3-5).
    pub const PAPER: [Metric; 3] = [Metric::Onset, Metric::TotalAssistance, Metric::Accuracy];
    /// Every metric, in report order.
    pub const ALL: [Metric; 6] = [
        Metric::Onset,
        Metric::TotalAssistance,
        Metric::Accuracy,
        Metric::OnsetSeconds,
        Metric::TimeToGoal,
        Metric::ModeSwitches,
    ];

    /// Column and key name.
    pub const fn name(self) -> &'static str {
        match self {
            Metric::Onset => "onset",
            Metric::TotalAssistance => "total_assistance",
            Metric::Accuracy => "accuracy",
            Metric::OnsetSeconds => "onset_s",
            Metric::TimeToGoal => "time_to_goal_s",
            Metric::ModeSwitches => "mode_switches",
        }
    }

    /// Caption (the paper's for its three).
    pub const fn title(self) -> &'static str {
        match self {
            Metric::Onset => "Initial onset of assistance",
            Metric::TotalAssistance => "Total amount of assistance",
            Metric::Accuracy => "Inference accuracy",
            Metric::OnsetSeconds => "Onset of assistance (s)",
            Metric::TimeToGoal => "Time to goal (s), reached trials",
            Metric::ModeSwitches => "Mode switches",
        }
    }

    /// Whether a lower value is better.
    pub const fn lower_is_better(self) -> bool {
        matches!(
            self,
            Metric::Onset | Metric::OnsetSeconds | Metric::TimeToGoal | Metric::ModeSwitches
        )
    }
}
