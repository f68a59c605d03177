//! The coupled vehicle–bridge system and its Newmark-β integration.
