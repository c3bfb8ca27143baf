//! The paper's validation cases (section 4): block against a rigid wall (Fig. 6).

pub mod wall;
