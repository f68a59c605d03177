//! Spatial road profiles: filtered white noise, harmonic superposition, measured data.
