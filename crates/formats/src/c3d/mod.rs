//! C3D reader and writer (being written).
