//! Geometric partitioning (the paper's Section 4.2): size and angle cuts.
