//! One module per subcommand.

pub mod bench;
pub mod info;
pub mod limits;
pub mod merge;
pub mod notes;
pub mod plot;
pub mod reproduce;
pub mod road;
pub mod run;
pub mod sweep;
