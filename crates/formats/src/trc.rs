//! TRC marker files and OpenSim .mot/.sto tables (being written).
