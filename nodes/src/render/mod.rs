//! Software rendering of meshes, cuts and paths to PNG.
