//! BVH reader and writer (being written).
