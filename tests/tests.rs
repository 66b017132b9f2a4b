//! Integration tests of robbie, built as one binary; each stage has its own module.

mod bad_input;
mod emulator;
mod lang;
mod store;
mod tidy;
mod support;
