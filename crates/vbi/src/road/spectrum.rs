//! Road roughness spectra: ISO 8608 classes, the paper's names and convention.
