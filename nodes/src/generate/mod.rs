//! Analytic SDQ surfaces that need no file.
