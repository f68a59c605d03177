//! Impact factors and statistics.
