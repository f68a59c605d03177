//! Scenario files (TOML) → validated [`vbi::model::Model`].
