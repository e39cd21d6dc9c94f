//! Synthetic measured records from a known element (to be written).
