//! ASF/AMC reader (being written).
