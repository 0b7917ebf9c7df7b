//! Barrier-function gains of law (21), [12] and [13]. (Filled by the barrier-family issue.)
