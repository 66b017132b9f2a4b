//! Integration tests of robbie, built as one binary; each stage has its own module.

mod bad_input;
mod lang;
mod store;
mod support;
