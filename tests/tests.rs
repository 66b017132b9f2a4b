//! Integration tests of robbie, built as one binary; each stage has its own module.

mod bad_input;
mod concepts;
mod crash;
mod demo;
mod emulator;
mod exit_codes;
mod explain;
mod explain_svg;
mod fuzz;
mod lang;
mod json;
mod learn;
mod hierarchy;
mod pddl;
mod physics;
mod plan;
mod query;
mod render;
mod store;
mod tidy;
mod wells;
mod support;
