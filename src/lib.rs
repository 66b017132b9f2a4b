//! robbie: watch one demonstration of a manipulator, explain it, learn a schema, plan from any start.
//!
//! Data flows one way: facts text ([`lang`]) -> typed knowledge ([`Doc`], [`Episode`]) ->
//! store ([`Kb`]) -> emulator -> rules -> explanation -> generalizer -> library -> planner.
//! `ARCHITECTURE.md` has the map.
//!
//! Start at [`Robbie`]: `Robbie::open(store)` (or `in_memory()`), then `load`, `library`,
//! `explain`, `learn` and `plan`, as the CLI does. `examples/teach.rs` teaches the paper's
//! demonstration and plans its figure 6 in under 40 lines (and runs under `cargo test`).

pub mod lang;

mod api;
mod checks;
mod concepts;
mod embedded_files;
mod explain;
mod emulator;
mod kb;
mod mechanism;
mod pddl;
mod plan;
mod planner;
mod knowledge;
mod learn;
mod load_doc;
mod markup;
mod render;
mod rules;
mod schema;
mod solid;
mod storage;
mod store_check;
mod suggest;
mod vocab;
mod world;

pub mod embedded {
    //! The facts files built into the binary.
    pub use crate::embedded_files::{DOMAIN, PAPER, SCHEMATA};
}

pub use kb::{block_srcs, episode_of, knowledge_srcs, EpisodeRecord, ExplanationRecord, Kb, LoadError, LoadReport, PreparedLoad, StoredSchema};
pub use load_doc::LoadDoc;
pub use knowledge::{check_doc, read_episode, read_pose, Doc, Episode, Src, MAX_LENGTH};
pub use lang::{LangError, LangErrorKind};
pub use storage::{Batch, Manifest, MemStorage, SledStorage, Storage, StoreError};
pub use store_check::{check_records, check_store, repair_store, CheckReport, Problem, RepairReport};
pub use world::{
    Command, CommandIndex, FingerSpec, GripperSpec, GripperStart, PieceDef, PieceId, Pose, Primitive, Solid, Table, Tolerances, World,
};
pub use checks::{check_rules, check_solids};
pub use concepts::{classify, concepts, schema_concepts, schema_goal, Classification, ClassifyError, Concept, Failing, RoleClass, Verdict};
pub use suggest::did_you_mean;
pub use api::{library, load_checked, load_files_checked, Robbie, RobbieError};
pub use explain::{answers as explanation_answers, command_list as explanation_command_list, digest as explanation_digest, digest_by as explanation_digest_by, Build as ExplanationBuild, from_answers as explanation_from_answers, episode_engine, episode_engine_for, explain, graph as explanation_graph, ExplainConfig, ExplainError, Explanation, ExplanationGraph, GraphEdge, GraphNode, FluentUse, Instance, InstanceId, Network, Observation, Refusal, Source, to_svg as explanation_svg, Why, WhyStep};
pub use vocab::relations::{relation, Arg as RelationArg, RelKind, Relation, RELATIONS};
pub use vocab::{GoalRules, Library};
pub use rules::{
    Answer, ArgMode, BuiltinFn, BuiltinId, Candidate, Config as RulesConfig, Engine, EvalBudget, EvalStats, Fact, FactId, Proof, RelId, RuleId, RulesError, Value, WhyNot, Stopped, Limit, MAX_DERIVED, MAX_MILLIS, relevant_clauses,
};
pub use learn::{generalize, LearnError, Learned, Reduced, Replaced};
pub use planner::{
    bindings, bindings_with, exhaustive_plan, exhaustive_plan_with, goal_holds, goal_rules, plan, plan_all, plan_constrained, plan_sequential, static_holds, tie, Tie, Binding, Budget, ExhaustiveConfig, ExhaustiveResult, Merge, Plan, PlannedCommand, StopReason,
};
pub use pddl::{export as export_pddl, Pddl, PddlError};
pub use plan::{command_count, count_args, command_text, generate, generate_samples, samples, plan_text, run_commands, Arg, Fluents, Footprint, GenError, Operators, PlanConfig, PlanFailure, GENERATORS, SAMPLES};
pub use mechanism::{joint_types, End, Hook, Joint, JointType, Range, Var};
pub use schema::{read_schemata, ConceptRole, Replacement, Schema, SchemaId, SchemaKind};
pub use emulator::{facts as state, approach_up, check_start, pose_from_term, pose_term, simulate, PoseTermError, Blocker, Emulator, Fall, GripperState, Outcome, StartError, StepReport, Trace, TraceStep, Unstable};
pub use solid::{
    clearance_profile_profile, clearance_shaft_hole, coaxial_axis_axis, facing_frame, fit_shaft_hole, gripper_parts, lineup_profile_profile, turn_shaft_hole, BoundKind, Facing, Fit, GripperPart, Hole, HoleKind, Holes, Jaws, Model,
    Obstacle, PieceModel, Profile, Shaft, SolidError, SolidErrorKind, Surface, Sweep, Travel,
};
pub use render::{draw, Framing, png, replay, state_at, storyboard, svg, ArmState, Bounds, Drawing, PieceDrawing, Point2, RenderError, Stroke, StoryFrame, SvgConfig, View};
