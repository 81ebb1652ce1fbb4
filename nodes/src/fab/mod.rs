//! Fabrication geometry (the paper's Sections 3.1, 3.2, 4.3): print paths, offset, tolerance,
//! orientation, support and ribs.
